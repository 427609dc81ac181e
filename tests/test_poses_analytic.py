"""Pose solver against cases whose answer is known by hand (docs/design.md §3, §5)."""
import math

import numpy as np
import pytest

import wits

MODES = ["small_angle", "exact"]
CELL = 0.05


def plane(gx, gy, size=20.0):
    """Terrain z = gx * x + gy * y over [0, size]^2 (values at cell centres)."""
    n = int(size / CELL)
    c = (np.arange(n) + 0.5) * CELL
    X, Y = np.meshgrid(c, size - c)  # row 0 is the northern edge
    return wits.Terrain.from_array(gx * X + gy * Y, cell_size=CELL)


@pytest.mark.parametrize("key", wits.rovers.names())
@pytest.mark.parametrize("mode", MODES)
def test_flat_ground_gives_the_nominal_pose(key, mode):
    rover = wits.rovers.get(key)
    p = wits.solve_poses(plane(0, 0), rover, [8.0, 10.0, 12.0], [9.0, 10.0, 11.0], [0.0, 123.0, 301.0], mode=mode)
    for name in ("pitch_deg", "roll_deg", "tilt_deg", "rocker_left_deg", "rocker_right_deg",
                 "bogie_left_deg", "bogie_right_deg"):
        np.testing.assert_allclose(getattr(p, name), 0.0, atol=1e-9, err_msg=name)
    np.testing.assert_allclose(p.z, -rover.ground_z, atol=1e-9)
    np.testing.assert_allclose(p.clearance_m, rover.nominal_clearance, atol=1e-9)
    np.testing.assert_allclose(p.wheel_z, rover.wheel_radius, atol=1e-9)
    assert (p.flags == 0).all()


# Tolerances of the small-angle chain on planes up to 10° (measured worst: pitch
# 0.26°, roll 0.16°, joints 0.29°); the exact solve is held to 1e-4°.
TOL = {"small_angle": 0.35, "exact": 1e-4}


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("key", ["m2020", "osr"])
@pytest.mark.parametrize("slope_deg,aspect_deg", [(8, 0), (8, 90), (10, 45), (6, 200), (9.5, 300)])
@pytest.mark.parametrize("heading", [0.0, 37.0, 90.0, 180.0, 250.0])
def test_planes_give_pitch_and_roll_from_the_slope(mode, key, slope_deg, aspect_deg, heading):
    # Uphill direction `aspect_deg` (compass); gradient g points uphill.
    g = math.tan(math.radians(slope_deg))
    gx, gy = g * math.sin(math.radians(aspect_deg)), g * math.cos(math.radians(aspect_deg))
    rover = wits.rovers.get(key)
    p = wits.solve_poses(plane(gx, gy), rover, 10.0, 10.0, heading, mode=mode)
    h = math.radians(heading)
    fwd = (math.sin(h), math.cos(h))
    right = (math.cos(h), -math.sin(h))
    along = gx * fwd[0] + gy * fwd[1]        # rise per metre forward
    across = gx * right[0] + gy * right[1]   # rise per metre to the right
    # On a plane the body lies in it: its x axis is the in-plane direction
    # over the heading (pitch = atan of the slope along it) and its y axis is
    # normal x forward; roll follows from that axis's rise (R[2,1] = cos p sin r).
    n = np.array([-gx, -gy, 1.0])
    n /= np.linalg.norm(n)
    x_b = np.array([fwd[0], fwd[1], along])
    x_b /= np.linalg.norm(x_b)
    y_b = np.cross(n, x_b)
    pitch = math.degrees(math.atan(along))
    roll = math.degrees(math.asin(y_b[2] / math.cos(math.atan(along))))
    if abs(across) < 1e-12:
        roll = 0.0
    tol = TOL[mode]
    assert float(p.pitch_deg) == pytest.approx(pitch, abs=tol)
    assert float(p.roll_deg) == pytest.approx(roll, abs=tol)
    assert float(p.tilt_deg) == pytest.approx(slope_deg, abs=tol)
    for joint in ("rocker_left_deg", "bogie_left_deg", "bogie_right_deg"):
        assert float(getattr(p, joint)) == pytest.approx(0.0, abs=tol), joint
    assert float(p.rocker_right_deg) == -float(p.rocker_left_deg)


def block_terrain(cx, cy, height, half=0.3):
    """Flat ground with a square block of ``height`` centred on (cx, cy)."""
    n = int(20 / CELL)
    c = (np.arange(n) + 0.5) * CELL
    X, Y = np.meshgrid(c, 20 - c)
    z = np.where((np.abs(X - cx) < half) & (np.abs(Y - cy) < half), height, 0.0)
    return wits.Terrain.from_array(z, cell_size=CELL)


def wheel_xy(rover, index, x=10.0, y=10.0):
    """Contact point of wheel ``index`` for a rover at (x, y) heading north."""
    w = rover.wheel_positions()[index]
    return x - w[1], y + w[0]  # heading north: forward = +y, left = -x


# Expected signs (docs/design.md §3) when one left wheel stands on a block a fifth of a
# wheel diameter high: (pitch, roll, rocker_left, bogie_left). The right bogie
# is not asserted: the body's roll puts the right wheels, which run on two
# different tracks, at different heights, so it articulates a little too.
SIGNS = {
    ("m2020", 0): (+1, +1, +1, -1),   # front wheel: rocker's own wheel lifts its front
    ("m2020", 1): (-1, +1, -1, +1),   # middle wheel: bogie front rises, rocker tips back
    ("m2020", 2): (-1, +1, -1, -1),   # rear wheel: bogie tips back, lifting the rocker's rear
    ("osr", 0): (+1, +1, +1, +1),     # front wheel on the bogie's front
    ("osr", 1): (+1, +1, +1, -1),     # middle wheel: bogie's rear end rises
    ("osr", 2): (-1, +1, -1, +1),     # rear wheel is the rocker's own
}


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("key,wheel", sorted(SIGNS))
def test_one_wheel_on_a_block_tilts_the_linkage_the_right_way(mode, key, wheel):
    rover = wits.rovers.get(key)
    cx, cy = wheel_xy(rover, wheel)
    h = 0.2 * rover.wheel_radius * 2
    p = wits.solve_poses(block_terrain(cx, cy, h, half=rover.wheel_radius * 1.2), rover, 10.0, 10.0, 0.0,
                         mode=mode)
    assert not (p.off_terrain | p.unreachable).any()
    got = [float(v) for v in (p.pitch_deg, p.roll_deg, p.rocker_left_deg, p.bogie_left_deg, p.bogie_right_deg)]
    for name, sign, value in zip(("pitch", "roll", "rocker_left", "bogie_left"), SIGNS[key, wheel], got):
        assert np.sign(value) == sign and abs(value) > 0.1, (name, value)
    assert abs(got[4]) < abs(got[3]), "the right bogie moves far less than the left"
    assert float(p.rocker_right_deg) == -got[2]
    # The raised wheel's axle is one block higher than the others.
    assert float(p.wheel_z[wheel]) == pytest.approx(rover.wheel_radius + h, abs=1e-6)  # heights are float32


@pytest.mark.parametrize("key,wheel", sorted(SIGNS))
def test_small_angle_matches_exact_on_a_block(key, wheel):
    rover = wits.rovers.get(key)
    cx, cy = wheel_xy(rover, wheel)
    terrain = block_terrain(cx, cy, 0.4 * rover.wheel_radius, half=rover.wheel_radius * 1.2)
    a, b = (wits.solve_poses(terrain, rover, 10.0, 10.0, 0.0, mode=m) for m in MODES)
    for name in ("pitch_deg", "roll_deg", "rocker_left_deg", "bogie_left_deg", "bogie_right_deg"):
        assert float(getattr(a, name)) == pytest.approx(float(getattr(b, name)), abs=0.1), name
    assert float(a.z) == pytest.approx(float(b.z), abs=0.005)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("key,wheel", [("m2020", 1), ("osr", 0)])
def test_a_step_taller_than_the_bogie_is_unreachable(mode, key, wheel):
    rover = wits.rovers.get(key)
    w = rover.wheel_positions()
    bogie_link = w[0, 0] - w[1, 0] if rover.bogie_carries == "front_middle" else w[1, 0] - w[2, 0]
    cx, cy = wheel_xy(rover, wheel)
    p = wits.solve_poses(block_terrain(cx, cy, 1.2 * bogie_link, half=rover.wheel_radius * 1.2), rover,
                         10.0, 10.0, 0.0, mode=mode)
    assert bool(p.unreachable) and not bool(p.off_terrain)
    assert np.isnan(p.pitch_deg) and np.isnan(p.clearance_m)
    assert "unreachable" in p.flag_names(0)


@pytest.mark.parametrize("mode", MODES)
def test_wheels_off_the_terrain_or_on_nodata_are_flagged(mode):
    rover = wits.rovers.get("m2020")
    z = np.zeros((400, 400))
    z[190:210, 100:120] = np.nan  # a nodata hole
    t = wits.Terrain.from_array(z, cell_size=CELL)
    hole_x, hole_y = 110 * CELL, 20 - 200 * CELL
    x_mid = rover.wheel_positions()[1, 0]
    p = wits.solve_poses(t, rover, [0.5, 10.0, hole_x + rover.wheel_positions()[1, 1]],
                         [10.0, 10.0, hole_y - x_mid], 0.0, mode=mode)
    assert p.off_terrain.tolist() == [True, False, True]
    assert np.isnan(p.pitch_deg[[0, 2]]).all() and np.isfinite(p.pitch_deg[1])


def test_limits_are_flagged_against_the_rover():
    rover = wits.rovers.get("m2020")
    steep = plane(math.tan(math.radians(35)), 0.0, size=30.0)
    p = wits.solve_poses(steep, rover, 15.0, 15.0, 90.0, mode="exact")
    assert bool(p.tilt_exceeded) and "tilt" in p.flag_names(0)
    gentle = plane(math.tan(math.radians(5)), 0.0)
    assert not wits.solve_poses(gentle, rover, 10.0, 10.0, 90.0).violation.any()
    # A block under the front-left wheel as high as a wheel diameter: rocker
    # over its 7° and a wheel step over one diameter.
    cx, cy = wheel_xy(rover, 0)
    p = wits.solve_poses(block_terrain(cx, cy, 0.6, half=0.35), rover, 10.0, 10.0, 0.0)
    assert bool(p.rocker_exceeded) and bool(p.bogie_exceeded)
    # The same block just ahead of the wheel, its edge within one radius.
    q = wits.solve_poses(block_terrain(cx, cy + 0.45, 0.6, half=0.35), rover, 10.0, 10.0, 0.0)
    assert bool(q.wheel_step_exceeded)


def test_a_rock_under_the_belly_lowers_the_clearance():
    rover = wits.rovers.get("m2020")
    flat = wits.solve_poses(plane(0, 0), rover, 10.0, 10.0, 0.0)
    # A 0.5 m rock centred under the belly, between belly sample rows.
    p = wits.solve_poses(block_terrain(10.13, 10.07, 0.5, half=0.1), rover, 10.0, 10.0, 0.0)
    assert float(p.clearance_m) == pytest.approx(float(flat.clearance_m) - 0.5, abs=1e-6)
    assert bool(p.clearance_low)
