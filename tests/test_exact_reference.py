"""The pose solvers against an independent reference solver (docs/design.md §3-§5).

The reference below shares no code with ``wits.rover``: its forward
kinematics are built from the geometry with scipy's ``Rotation`` and the six
contact equations are solved by ``scipy.optimize.least_squares``. Only the
terrain sampling (``Terrain.height``, bilinear) is shared, because that *is*
the contact model's ground. So agreement here checks the product's frames,
signs, linkage and Newton solve at once, on terrain where nobody knows the
answer by hand.
"""
import math

import numpy as np
import pytest
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

import wits

# Unknowns of the contact problem, in the order of the reference's vector q.
COLS = ("z", "pitch_deg", "roll_deg", "rocker_left_deg", "bogie_left_deg", "bogie_right_deg")
ROVERS = ["m2020", "osr"]  # one of each bogie_carries layout


# -- independent reference -------------------------------------------------------------
def body_axles(rover, rocker_left, bogie_left, bogie_right):
    """Axle centres (6, 3) in the body frame for the joint angles (degrees), the wheel order of docs/design.md §3.7."""
    bogie_wheels = {"middle_rear": ("middle", "rear"), "front_middle": ("front", "middle")}[rover.bogie_carries]
    pivot = np.array([rover.bogie_pivot.x, 0.0, rover.bogie_pivot.z])
    out = []
    # The differential: the right rocker turns opposite to the left one.
    for side, rocker, bogie in ((1.0, rocker_left, bogie_left), (-1.0, -rocker_left, bogie_right)):
        # Both joints turn about axes parallel to body y; "forward end rises" for a
        # positive angle is a rotation by -angle about +y (Ry(θ) sends x to -z sin θ).
        rock = Rotation.from_euler("y", -rocker, degrees=True)  # about (0, ±pivot_y, 0)
        bog = Rotation.from_euler("y", -bogie, degrees=True)    # about the bogie pivot, in the rocker
        for name in ("front", "middle", "rear"):
            a = getattr(rover.wheels, name)
            p = np.array([a.x, 0.0, a.z])
            if name in bogie_wheels:
                p = pivot + bog.apply(p - pivot)
            p = rock.apply(p)  # a rotation about a y-parallel axis leaves y alone
            out.append([p[0], side * a.y, p[2]])
    return np.array(out)


def world_axles(rover, x, y, heading, q):
    """World axle centres for the pose q = (z, pitch, roll, rocker_left, bogie_left, bogie_right)."""
    z, pitch, roll, rocker, bogie_l, bogie_r = q
    # R = Rz(90° - heading) · Ry(-pitch) · Rx(roll): body x to the heading, nose up for
    # pitch > 0, left side up (right side down) for roll > 0.
    R = Rotation.from_euler("ZYX", [90.0 - heading, -pitch, roll], degrees=True)
    return np.array([x, y, z]) + R.apply(body_axles(rover, rocker, bogie_l, bogie_r))


def reference_pose(terrain, rover, x, y, heading, heading_only_xy=False):
    """Solve the six contact equations; returns q (as COLS) and the world axles.

    Every axle centre sits wheel_radius straight above the terrain at its own
    horizontal position. With ``heading_only_xy`` the heights are instead read
    once at the nominal wheel positions rotated by the heading alone (docs/design.md §5
    step 1): the contact model the small-angle chain approximates.
    """
    r = rover.wheel_radius
    if heading_only_xy:
        flat = world_axles(rover, x, y, heading, [0, 0, 0, 0, 0, 0])
        target = terrain.height(flat[:, 0], flat[:, 1]) + r

    def residuals(q):
        P = world_axles(rover, x, y, heading, q)
        ground = target if heading_only_xy else terrain.height(P[:, 0], P[:, 1]) + r
        return P[:, 2] - ground

    # Start level at the terrain height under the origin: no product pose as a seed.
    q0 = [float(terrain.height(x, y)) + r - rover.wheels.middle.z, 0, 0, 0, 0, 0]
    sol = least_squares(residuals, q0, method="lm", x_scale=[0.1, 1, 1, 1, 1, 1],
                        xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert np.abs(sol.fun).max() < 1e-9, "the reference solve did not converge"
    return sol.x, world_axles(rover, x, y, heading, sol.x)


# -- terrain and sampling --------------------------------------------------------------
# Rover-scaled smooth terrain: wavelengths of a few wheelbases, slopes up to 12°.
SCALE = {"m2020": dict(size=24.0, wavelength=(4.0, 12.0)), "osr": dict(size=8.0, wavelength=(1.5, 4.0))}


def smooth_terrain(key, seed, max_slope_deg=12.0):
    """Sum of four plane waves with random directions and phases, scaled to a steepest slope."""
    rng = np.random.default_rng(seed)
    size, (lo, hi) = SCALE[key]["size"], SCALE[key]["wavelength"]
    cell = float(rng.uniform(0.05, 0.1))
    n = int(size / cell)
    c = (np.arange(n) + 0.5) * cell
    X, Y = np.meshgrid(c, n * cell - c)  # row 0 = north, values at cell centres
    k = 2 * np.pi / rng.uniform(lo, hi, 4)
    theta, phase = rng.uniform(0, 2 * np.pi, (2, 4))
    amp = rng.uniform(0.5, 1.0, 4) / k  # equal slope shares, so no wave dominates
    z = sum(a * np.sin(kk * (np.cos(t) * X + np.sin(t) * Y) + p) for a, kk, t, p in zip(amp, k, theta, phase))
    g_row, g_col = np.gradient(z, cell)
    z *= math.tan(math.radians(max_slope_deg)) / np.hypot(g_row, g_col).max()  # steepest slope = max_slope
    return wits.Terrain.from_array(z, cell_size=cell, origin=(0.0, n * cell)), rng


def random_stations(rng, key, n):
    """Positions well inside the terrain (every wheel on it) and any heading."""
    size = SCALE[key]["size"]
    return rng.uniform(0.25 * size, 0.75 * size, (2, n)), rng.uniform(0.0, 360.0, n)


def as_q(poses):
    return np.stack([np.asarray(getattr(poses, c), dtype=float) for c in COLS], axis=-1)


# -- 1+2: exact mode against the reference ---------------------------------------------
@pytest.mark.parametrize("key", ROVERS)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_exact_mode_matches_the_independent_reference(key, seed):
    rover = wits.rovers.get(key)
    terrain, rng = smooth_terrain(key, seed)
    (xs, ys), hs = random_stations(rng, key, 20)
    p = wits.solve_poses(terrain, rover, xs, ys, hs, mode="exact")
    assert ((p.flags & int(wits.PoseFlag.OFF_TERRAIN | wits.PoseFlag.UNREACHABLE)) == 0).all()
    got = as_q(p)
    for i in range(xs.size):
        q, axles = reference_pose(terrain, rover, xs[i], ys[i], hs[i])
        # Measured agreement: ~1e-8° and ~1e-10 m (both solve to ~1e-9 m of contact error).
        np.testing.assert_allclose(got[i, 0], q[0], atol=1e-4, err_msg=f"z, pose {i}")
        np.testing.assert_allclose(got[i, 1:], q[1:], atol=1e-3, err_msg=f"angles {COLS[1:]}, pose {i}")
        np.testing.assert_allclose(p.wheel_z[i], axles[:, 2], atol=1e-4, err_msg=f"wheel_z, pose {i}")
    np.testing.assert_array_equal(p.rocker_right_deg, -p.rocker_left_deg)
    # tilt = angle of the body z axis from the vertical: cos(tilt) = cos(pitch)·cos(roll).
    pr = np.radians(got[:, 1:3])
    np.testing.assert_allclose(np.cos(np.radians(p.tilt_deg)), np.cos(pr[:, 0]) * np.cos(pr[:, 1]), atol=1e-9)


# -- 3: small-angle against exact ------------------------------------------------------
# Worst |small_angle - exact| over 3 terrains x 300 poses with tilt < 10° per rover
# (measured; the tolerances keep ~30% headroom):
#              z [m]   pitch   roll   rocker  bogie [deg]   (95th percentile of angles)
#   m2020    0.011    0.42    0.42   0.34    0.73          <= 0.30
#   osr      0.0049   0.66    0.64   0.25    0.60          <= 0.31
# The error is the seed's heading-only wheel placement (docs/design.md §5 step 1): tilt
# and joint angles move the axles (0.63 m below the m2020 pivots) sideways,
# ~0.11 m at 10°, and the heights read there are those of a sheared, not a
# rotated, rover. The chain itself is not the cause (next test): on terrain of
# twice the wavelengths the worst bogie error halves (0.73° -> 0.23° m2020).
SMALL_TOL = {"m2020": (0.015, 0.55, 0.55, 0.45, 0.95), "osr": (0.0065, 0.85, 0.85, 0.35, 0.8)}


@pytest.mark.parametrize("key", ROVERS)
def test_small_angle_stays_close_to_exact_below_10_degrees(key):
    rover = wits.rovers.get(key)
    worst = np.zeros(5)
    for seed in (10, 11, 12):
        terrain, rng = smooth_terrain(key, seed)
        (xs, ys), hs = random_stations(rng, key, 300)
        ex = wits.solve_poses(terrain, rover, xs, ys, hs, mode="exact")
        sa = wits.solve_poses(terrain, rover, xs, ys, hs, mode="small_angle")
        keep = ex.tilt_deg < 10.0
        assert keep.sum() > 200 and (ex.flags[keep] == 0).all() and (sa.flags[keep] == 0).all()
        d = np.abs(as_q(sa) - as_q(ex))[keep]
        bogie = d[:, 4:].max(axis=1)  # both bogies in one column
        worst = np.maximum(worst, [d[:, 0].max(), d[:, 1].max(), d[:, 2].max(), d[:, 3].max(), bogie.max()])
    names = ("z", "pitch", "roll", "rocker", "bogie")
    for name, w, tol in zip(names, worst, SMALL_TOL[key]):
        assert w <= tol, f"{key}: small_angle {name} differs from exact by {w:.4f} (> {tol})"


# Given the same heading-only heights, the small-angle chain should reproduce
# the rigid linkage closely. Measured worst (30 poses): z 5.5 / 2.5 mm, pitch
# 0.02°, roll 0.02 / 0.08°, rocker 0.02°, bogie 0.08 / 0.11° (m2020 / osr). The
# chain before commit 3ceb2b6 read the non-level rocker link's angle over its
# nominal horizontal run (rotations shrunk by cos²) and was ~1° off here.
CHAIN_TOL = {"m2020": (0.008, 0.1, 0.1, 0.1, 0.2), "osr": (0.004, 0.1, 0.15, 0.1, 0.25)}


@pytest.mark.parametrize("key", ROVERS)
def test_small_angle_chain_solves_its_own_contact_model(key):
    rover = wits.rovers.get(key)
    terrain, rng = smooth_terrain(key, 20)
    (xs, ys), hs = random_stations(rng, key, 30)
    sa = as_q(wits.solve_poses(terrain, rover, xs, ys, hs, mode="small_angle"))
    ref = np.array([reference_pose(terrain, rover, *v, heading_only_xy=True)[0] for v in zip(xs, ys, hs)])
    d = np.abs(sa - ref)
    worst = [d[:, 0].max(), d[:, 1].max(), d[:, 2].max(), d[:, 3].max(), d[:, 4:].max()]
    for name, w, tol in zip(("z", "pitch", "roll", "rocker", "bogie"), worst, CHAIN_TOL[key]):
        assert w <= tol, f"{key}: small_angle {name} is {w:.4f} off its own contact model (> {tol})"


# -- 4: exact mode on planes -----------------------------------------------------------
@pytest.mark.parametrize("key", ROVERS)
@pytest.mark.parametrize("seed", range(6))
def test_exact_mode_on_a_plane_lies_in_the_plane(key, seed):
    rng = np.random.default_rng(100 + seed)
    incl, aspect, heading = rng.uniform(2.0, 20.0), rng.uniform(0, 360), rng.uniform(0, 360)
    a, b = math.tan(math.radians(incl)) * np.array([math.sin(math.radians(aspect)), math.cos(math.radians(aspect))])
    x0 = y0 = 5.0
    cell = 0.05
    c = (np.arange(200) + 0.5) * cell
    X, Y = np.meshgrid(c, 10.0 - c)
    terrain = wits.Terrain.from_array(a * (X - x0) + b * (Y - y0), cell_size=cell)  # small values: float32-safe
    rover = wits.rovers.get(key)
    p = wits.solve_poses(terrain, rover, x0, y0, heading, mode="exact")
    h = math.radians(heading)
    along = a * math.sin(h) + b * math.cos(h)    # rise per metre forward
    left = -a * math.cos(h) + b * math.sin(h)    # rise per metre to the left
    n = math.sqrt(1 + a * a + b * b)
    # Body z = plane normal. pitch = atan(slope along the heading). Roll turns about
    # the pitched x axis, so sin(roll) = rise of body y = left / n, i.e.
    # roll = atan(left · cos pitch): the slope across seen in the pitched frame; it
    # is > 0 when the ground rises to the left (right side down, docs/design.md §3).
    expect = {"pitch_deg": math.degrees(math.atan(along)), "roll_deg": math.degrees(math.asin(left / n)),
              "tilt_deg": incl, "rocker_left_deg": 0.0, "rocker_right_deg": 0.0,
              "bogie_left_deg": 0.0, "bogie_right_deg": 0.0}
    for name, value in expect.items():
        assert float(getattr(p, name)) == pytest.approx(value, abs=1e-4), name
    # Axles: a plane wheel_radius (vertically) above the ground; the origin sits
    # -wz along the normal above it, i.e. -wz·n vertically.
    r, wz = rover.wheel_radius, rover.wheels.middle.z
    assert float(p.z) == pytest.approx(r - wz * n, abs=1e-5)
    q = [r - wz * n, expect["pitch_deg"], expect["roll_deg"], 0, 0, 0]
    axles = world_axles(rover, x0, y0, heading, q)
    ground = a * (axles[:, 0] - x0) + b * (axles[:, 1] - y0)
    np.testing.assert_allclose(p.wheel_z, ground + r, atol=1e-5)
    # The reference agrees with the closed form too (it is checked, not trusted).
    np.testing.assert_allclose(reference_pose(terrain, rover, x0, y0, heading)[0], q, atol=1e-6)
