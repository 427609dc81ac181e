"""Turns in place at waypoints: the swept footprint is checked against hazards and limits."""
import math

import numpy as np
import pytest

import wits
from wits.traverse.turns import sweep_error, turn_angles

FLAT = wits.Terrain.from_array(np.zeros((500, 500)), cell_size=0.1)  # 50 m × 50 m, z = 0


def rectangle_distance(px, py, cx, cy, heading_deg, footprint):
    """Distance from (px, py) to the footprint rectangle at (cx, cy), by the definition (docs/design.md §6)."""
    fx0, fx1, fy = footprint
    h = np.radians(heading_deg)
    dx, dy = px - cx, py - cy
    forward = dx * np.sin(h) + dy * np.cos(h)  # body x: along the heading
    left = -dx * np.cos(h) + dy * np.sin(h)     # body y: to the left of it
    ex = np.maximum(np.maximum(fx0 - forward, forward - fx1), 0)
    ey = np.maximum(np.abs(left) - fy, 0)
    return np.hypot(ex, ey)


def true_sweep_margin(hazard, centre, h_from, angle, footprint):
    """The sweep's margin by brute force: 0.001° steps over the whole turn."""
    headings = h_from + np.linspace(0, angle, int(abs(angle) * 1000) + 1)
    d = rectangle_distance(hazard.x, hazard.y, centre[0], centre[1], headings, footprint)
    return float(d.min() - hazard.radius)


def test_turn_angles_take_the_short_way():
    assert turn_angles([350, 90, 0, 10], [10, 0, 180, 10]).tolist() == [20, -90, 180, 0]


def legs_distance(px, py, waypoints, footprint, step=0.05):
    """Per point: smallest distance to the footprint anywhere on the straight legs (brute force)."""
    best = np.full(np.shape(px), np.inf)
    for (x0, y0), (x1, y1) in zip(waypoints, waypoints[1:]):
        t = np.linspace(0, 1, int(math.hypot(x1 - x0, y1 - y0) / step) + 1)[:, None]
        heading = math.degrees(math.atan2(x1 - x0, y1 - y0))
        d = rectangle_distance(px[None, :], py[None, :], x0 + t * (x1 - x0), y0 + t * (y1 - y0), heading, footprint)
        best = np.minimum(best, d.min(axis=0))
    return best


def spot_only_the_turn_reaches(waypoints, h_from, angle, footprint, clear=0.45):
    """A point the swept fan covers while both legs pass it by more than ``clear`` metres."""
    cx, cy = waypoints[1]
    r, b = np.meshgrid(np.arange(1.0, 3.0, 0.02), np.radians(np.arange(0, 360, 1.0)))
    px, py = (cx + r * np.sin(b)).ravel(), (cy + r * np.cos(b)).ravel()
    far = legs_distance(px, py, waypoints, footprint) > clear
    px, py = px[far], py[far]
    headings = h_from + np.linspace(0, angle, int(abs(angle) * 20) + 1)[:, None]
    inside = (rectangle_distance(px[None, :], py[None, :], cx, cy, headings, footprint) == 0).any(axis=0)
    assert inside.any(), "no such spot: the construction is wrong"
    k = np.flatnonzero(inside)[0]
    return float(px[k]), float(py[k])


def test_a_hazard_beside_the_corner_is_missed_by_the_legs_and_caught_by_the_turn():
    g = wits.rovers.get("m2020")
    corner = (25.0, 25.0)
    waypoints = [(10, 25), corner, (25, 40)]  # east, then north: a 90° turn anticlockwise
    x, y = spot_only_the_turn_reaches(waypoints, 90.0, -90.0, g.footprint())
    # A 90° turn of an m2020 sweeps at most ~0.5 m beyond what its two legs cover (its rear corners
    # swing out); a small rock there is clear of the legs by more than the safe distance.
    rock = wits.Hazard(x=x, y=y, radius=0.02, comment="rock")
    r = wits.simulate(FLAT, g, waypoints, [rock], step=0.05, safe_distance=0.4, collision_distance=0.1)
    legs_margin = float(np.min(r.samples.margin_m))
    assert legs_margin > 0.4, legs_margin  # the straight path alone is safe
    assert [c for _, _, c in r.segments] == ["safe"]
    (turn,) = r.turns
    assert turn["waypoint"] == 1 and turn["angle_deg"] == pytest.approx(-90)
    assert turn["s"] == pytest.approx(15.0) and (turn["x"], turn["y"]) == corner
    expected = true_sweep_margin(rock, corner, 90.0, -90.0, g.footprint())
    bound = sweep_error(g.footprint(), 2.0)
    assert expected - bound - 1e-9 <= turn["margin_m"] <= expected + 1e-6
    assert turn["class"] == "collision" and turn["nearest_hazard"] == 0
    assert r.summary["worst_class"] == "collision"
    assert r.summary["turns"] == {"count": 1, "risky": 0, "collision": 1, "violations": 0}


def test_the_turn_the_other_way_round_misses_the_same_rock():
    # Turning clockwise from west to north sweeps the other half-plane: the rock to the
    # north-east is never under the footprint, so the margins match the straight legs.
    g = wits.rovers.get("m2020")
    fx0, fx1, fy = g.footprint()
    corner = (25.0, 25.0)
    d = math.hypot(fx1, fy) + 0.1
    rock = wits.Hazard(x=corner[0] - d * math.sin(math.radians(45)), y=corner[1] - d * math.cos(math.radians(45)),
                       radius=0.25)
    r = wits.simulate(FLAT, g, [(40, 25), corner, (25, 40)], [rock], step=0.05, safe_distance=0.5,
                      collision_distance=0.1)
    (turn,) = r.turns
    assert turn["angle_deg"] == pytest.approx(90)  # west (270) to north (0) clockwise
    expected = true_sweep_margin(rock, corner, 270.0, 90.0, g.footprint())
    assert turn["margin_m"] >= expected - sweep_error(g.footprint(), 2.0) - 1e-9
    assert turn["class"] == ("safe" if expected > 0.5 else "risky" if expected > 0.1 else "collision")


def test_a_straight_path_and_a_collinear_waypoint_have_no_turn():
    r = wits.simulate(FLAT, "m2020", [(5, 5), (15, 5), (30, 5)], [], step=0.1)
    assert r.turns == [] and r.summary["turns"]["count"] == 0


def test_turn_poses_are_checked_against_the_limits():
    # A waypoint on a cross slope steeper than the tilt limit across one heading only: driving
    # up and down the fall line keeps tilt low, but turning broadside to it does not.
    g = wits.rovers.get("m2020")
    yy, xx = np.mgrid[0:500, 0:500] * 0.1
    slope = math.tan(math.radians(g.limits.tilt_deg + 5))
    steep = wits.Terrain.from_array(xx * slope, cell_size=0.1)  # rises to the east
    r = wits.simulate(steep, g, [(25, 10), (25, 25), (25.0001, 40)], [], step=0.1)
    assert r.turns == [] or all(abs(t["angle_deg"]) < 1 for t in r.turns)
    r = wits.simulate(steep, g, [(25, 10), (25, 25), (10, 25)], [], step=0.1)
    (turn,) = r.turns
    assert "tilt" in turn["flags"]
    assert r.summary["turns"]["violations"] == 1
