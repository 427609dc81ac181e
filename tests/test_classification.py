"""Hand-computed hazard margins and classes (docs/design.md §6) on flat terrain with the m2020 footprint.

The footprint is ``(x_min, x_max, y_half)`` in the body frame (x forward, y
left): the rectangle spanning the wheels' contact patches. A hazard's margin
is its centre's horizontal distance to that rectangle (0 inside) minus its
radius; a sample's margin is the minimum over all hazards.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import wits
from wits.traverse import HazardIndex, classify

ROVER = wits.rovers.get("m2020")
X_MIN, X_MAX, Y_HALF = ROVER.footprint()
FLAT = wits.Terrain.from_array(np.zeros((300, 300)), cell_size=0.1)   # 30 m x 30 m at z = 0
EAST = [(5.0, 10.0), (15.0, 10.0)]                                    # heading 90°, left = north


def run(waypoints, hazards, **kw):
    kw.setdefault("step", 0.1)
    return wits.simulate(FLAT, ROVER, waypoints, [wits.Hazard(**h) for h in hazards], **kw)


def test_m2020_footprint_from_the_wheels():
    r, w = ROVER.wheel_radius, ROVER.wheels
    assert (X_MIN, X_MAX) == pytest.approx((w.rear.x - r, w.front.x + r), abs=1e-12)
    assert Y_HALF == pytest.approx(max(w.front.y, w.middle.y, w.rear.y) + ROVER.wheel_width / 2, abs=1e-12)
    # nasa-jpl m2020 URDF: rear axle 1.07498 m behind, front 1.18502 m ahead of the middle
    # axle; the rocker pivot (body origin) 0.30402 m ahead of it; wheel Ø 0.525, track 2.369, width 0.40.
    assert (X_MIN, X_MAX, Y_HALF) == pytest.approx((-1.07498 - 0.30402 - 0.2625, 1.18502 - 0.30402 + 0.2625,
                                                   2.369 / 2 + 0.20), abs=1e-9)


def test_straight_ahead_of_the_end():
    r = run(EAST, [dict(x=18.0, y=10.0, radius=0.5)])
    x = r.samples.x
    # Ahead of every sample: centre to the front edge (x + X_MAX) minus the radius.
    np.testing.assert_allclose(r.samples.margin_m, 18.0 - (x + X_MAX) - 0.5, atol=1e-12)
    assert r.samples.margin_m[-1] == pytest.approx(3.0 - 1.1435 - 0.5, abs=1e-12)
    assert r.samples.margin_m.min() == r.samples.margin_m[-1]
    assert (r.samples.nearest_hazard == 0).all()


@pytest.mark.parametrize("heading_deg", [0.0, 30.0, 135.0, 200.0, 290.0])
def test_straight_ahead_at_any_heading(heading_deg):
    h = math.radians(heading_deg)
    fwd = np.array([math.sin(h), math.cos(h)])       # compass heading: clockwise from north
    start, end = np.array([15.0, 15.0]) - 4 * fwd, np.array([15.0, 15.0])
    hx, hy = end + 3.2 * fwd
    r = run([tuple(start), tuple(end)], [dict(x=hx, y=hy, radius=0.7)])
    assert r.samples.heading_deg[-1] == pytest.approx(heading_deg, abs=1e-9)
    assert r.samples.margin_m[-1] == pytest.approx(3.2 - X_MAX - 0.7, abs=1e-9)
    # and the same distance behind the start is measured to the rear edge
    bx, by = start - 3.2 * fwd
    r = run([tuple(start), tuple(end)], [dict(x=bx, y=by, radius=0.7)])
    assert r.samples.margin_m[0] == pytest.approx(3.2 - (-X_MIN) - 0.7, abs=1e-9)


@pytest.mark.parametrize("side_y, radius", [(12.5, 0.5), (7.5, 0.5), (13.0, 1.2)])
def test_beside_the_path(side_y, radius):
    r = run(EAST, [dict(x=10.0, y=side_y, radius=radius)])
    lateral = abs(side_y - 10.0) - Y_HALF - radius
    i = int(np.argmin(np.abs(r.samples.x - 10.0)))
    assert r.samples.x[i] == 10.0
    assert r.samples.margin_m[i] == pytest.approx(lateral, abs=1e-12)
    # every sample whose footprint spans x = 10 sees the hazard square to its side
    beside = (10.0 - r.samples.x >= X_MIN) & (10.0 - r.samples.x <= X_MAX)
    np.testing.assert_allclose(r.samples.margin_m[beside], lateral, atol=1e-12)
    assert r.samples.margin_m.min() == pytest.approx(lateral, abs=1e-12)


def test_beside_classes_along_the_drive():
    r = run(EAST, [dict(x=10.0, y=12.5, radius=0.5)])      # margin 2.5 - 1.3845 - 0.5 = 0.6155
    assert [c for *_, c in r.segments] == ["safe", "risky", "safe"]


@pytest.mark.parametrize("dx, dy, radius", [(0.0, 0.3, 0.2), (0.9, -1.2, 1.0), (-1.5, 1.3, 0.05), (0.0, 0.0, 3.0)])
def test_inside_the_footprint(dx, dy, radius):
    r = run(EAST, [dict(x=10.0 + dx, y=10.0 + dy, radius=radius)])
    i = int(np.flatnonzero(r.samples.x == 10.0)[0])
    assert r.samples.margin_m[i] == -radius
    assert r.samples.hazard_class[i] == "collision"


@pytest.mark.parametrize("corner, off", [("front_left", (0.3, 0.4)), ("front_right", (0.6, -0.8)),
                                         ("rear_left", (-1.2, 0.5)), ("rear_right", (-0.6, -0.8))])
def test_diagonal_to_a_corner(corner, off):
    """Beyond a corner in both body axes the margin is the Euclidean distance to that corner."""
    front = corner.startswith("front")
    sx, sy = (15.0, 10.0) if front else (5.0, 10.0)      # the end sample or the start sample
    cx = sx + (X_MAX if front else X_MIN)                 # heading east: body x = world x
    cy = sy + (Y_HALF if corner.endswith("left") else -Y_HALF)
    r = run(EAST, [dict(x=cx + off[0], y=cy + off[1], radius=0.1)])
    i = -1 if front else 0
    assert r.samples.margin_m[i] == pytest.approx(math.hypot(*off) - 0.1, abs=1e-12)
    assert r.samples.margin_m.min() == pytest.approx(r.samples.margin_m[i], abs=1e-12)


def test_thresholds_at_exactly_the_boundary_values():
    hazard = [dict(x=10.0, y=12.5, radius=0.5)]
    m = float(run(EAST, hazard).samples.margin_m.min())
    assert m == pytest.approx(2.5 - Y_HALF - 0.5, abs=1e-12)
    # margin == safe_distance -> risky, not safe
    r = run(EAST, hazard, safe_distance=m, collision_distance=m - 0.2)
    at = r.samples.margin_m == m
    assert at.any() and (r.samples.hazard_class[at] == "risky").all()
    # margin == collision_distance -> collision, not risky
    r = run(EAST, hazard, safe_distance=m + 0.2, collision_distance=m)
    assert (r.samples.hazard_class[r.samples.margin_m == m] == "collision").all()
    # a hair above each boundary moves the class up
    r = run(EAST, hazard, safe_distance=math.nextafter(m, -1.0), collision_distance=m - 0.2)
    assert (r.samples.hazard_class[r.samples.margin_m == m] == "safe").all()
    r = run(EAST, hazard, safe_distance=m + 0.2, collision_distance=math.nextafter(m, -1.0))
    assert (r.samples.hazard_class[r.samples.margin_m == m] == "risky").all()


def test_classify_boundaries_and_negative_distances():
    m = np.array([1.0, 0.3, 0.30000000000000004, 1.0000000000000002, -0.5, -0.2, np.inf])
    assert classify(m, 1.0, 0.3).tolist() == ["risky", "collision", "risky", "safe", "collision", "collision", "safe"]
    assert classify(np.array([-0.5, -0.2, 0.0]), 0.0, -0.5).tolist() == ["collision", "risky", "risky"]


def test_no_hazards_is_safe_everywhere():
    r = run(EAST, [])
    assert np.isinf(r.samples.margin_m).all() and (r.samples.nearest_hazard == -1).all()
    assert r.segments == [(0.0, 10.0, "safe")]


# -- the spatial index against brute force -------------------------------------
def pair_margins(px, py, heading_deg, hx, hy, hr):
    """Margin of each hazard to each sample (broadcast): rotate into the body frame, clip to the rectangle."""
    h = np.radians(heading_deg)
    dx, dy = hx - px, hy - py
    bx = dx * np.sin(h) + dy * np.cos(h)                 # forward
    by = -dx * np.cos(h) + dy * np.sin(h)                # left
    cx, cy = np.clip(bx, X_MIN, X_MAX), np.clip(by, -Y_HALF, Y_HALF)
    return np.hypot(bx - cx, by - cy) - hr


def brute_margins(px, py, heading_deg, hx, hy, hr):
    """Minimum over all hazards, sample by sample (in blocks to bound memory)."""
    out = np.empty(px.size)
    for a in range(0, px.size, 128):
        b = slice(a, a + 128)
        out[b] = pair_margins(px[b, None], py[b, None], heading_deg[b, None], hx[None], hy[None], hr[None]).min(1)
    return out


def random_hazards(rng, n):
    x, y = rng.uniform(-10, 40, n), rng.uniform(-10, 40, n)
    r = np.exp(rng.uniform(math.log(0.005), math.log(3.0), n))
    big = rng.random(n) < 0.002                           # a few zones tens of metres across
    r[big] = rng.uniform(10.0, 30.0, big.sum())
    return x, y, r


@pytest.mark.parametrize("seed", [0, 1])
def test_ten_thousand_hazards_match_brute_force(seed):
    rng = np.random.default_rng(seed)
    hx, hy, hr = random_hazards(rng, 10_000)
    wps = [tuple(p) for p in rng.uniform(3, 27, (6, 2))]
    zones = [dict(x=a, y=b, radius=c) for a, b, c in zip(hx, hy, hr)]
    r = wits.simulate(FLAT, ROVER, wps, zones, step=0.1)
    s = r.samples
    want = brute_margins(s.x, s.y, s.heading_deg, hx, hy, hr)
    np.testing.assert_allclose(s.margin_m, want, atol=1e-9, rtol=0)
    # the reported nearest hazard is one that gives that minimum
    j = s.nearest_hazard
    np.testing.assert_allclose(pair_margins(s.x, s.y, s.heading_deg, hx[j], hy[j], hr[j]), want, atol=1e-9)
    np.testing.assert_array_equal(s.hazard_class, classify(want, 1.0, 0.3))


def test_far_huge_hazard_behind_many_near_small_ones():
    """The nearest centres are tiny zones; a far, huge zone still gives the minimum margin."""
    rng = np.random.default_rng(7)
    n = 5000
    ang = rng.uniform(0, 2 * np.pi, n)
    hx, hy = 15 + 4.0 * np.cos(ang), 15 + 4.0 * np.sin(ang)   # a ring of pebbles 4 m out
    hr = np.full(n, 0.01)
    hx, hy, hr = np.append(hx, 15.0 + 40.0), np.append(hy, 15.0), np.append(hr, 39.0)
    px, py, head = np.array([15.0, 15.0, 14.5]), np.array([15.0, 15.5, 15.0]), np.array([0.0, 45.0, 270.0])
    idx = HazardIndex(hx, hy, hr)
    got, which = idx.margins(px, py, head, ROVER.footprint())
    want = brute_margins(px, py, head, hx, hy, hr)
    np.testing.assert_allclose(got, want, atol=1e-12)
    assert (which == n).all()


def footprint_margins(px, py, heading_deg, hx, hy, hr, footprint):
    """All pairs for any footprint ``(x_min, x_max, y_half)``, sample by sample: (minimum, which)."""
    fx0, fx1, fy = footprint
    h = np.radians(heading_deg)[:, None]
    dx, dy = hx[None] - px[:, None], hy[None] - py[:, None]
    bx, by = dx * np.sin(h) + dy * np.cos(h), -dx * np.cos(h) + dy * np.sin(h)
    m = np.hypot(bx - np.clip(bx, fx0, fx1), by - np.clip(by, -fy, fy)) - hr[None]
    return m.min(1), m.argmin(1)


@pytest.mark.parametrize("footprint", [ROVER.footprint(), (0.8, 2.0, 0.4), (-3.0, -1.0, 1.2)],
                         ids=["m2020", "ahead of the origin", "behind the origin"])
def test_scattered_far_and_repeated_samples_match_brute_force(footprint):
    """Samples that are not a path (scattered, far from every hazard, the same point at many headings, as
    the route search and the turns in place ask) get the exact minimum too, whatever the footprint."""
    rng = np.random.default_rng(3)
    hx, hy, hr = random_hazards(rng, 3000)
    hx, hy = hx * 0.2 + 100.0, hy * 0.2 + 100.0                     # a dense cluster 100 m off
    scattered = rng.uniform(-20, 140, (500, 2))
    on_cluster = rng.uniform(98, 110, (500, 2))
    turning = np.repeat([[101.0, 103.0]], 72, axis=0)
    pts = np.vstack([scattered, on_cluster, turning])
    heading = np.concatenate([rng.uniform(0, 360, 1000), np.arange(72) * 5.0])
    got, which = HazardIndex(hx, hy, hr).margins(pts[:, 0], pts[:, 1], heading, footprint)
    want, _ = footprint_margins(pts[:, 0], pts[:, 1], heading, hx, hy, hr, footprint)
    np.testing.assert_allclose(got, want, atol=1e-9, rtol=0)
    for k in range(0, pts.shape[0], 37):  # the reported hazard is one that gives the minimum
        j = which[k:k + 1]
        m, _ = footprint_margins(pts[k:k + 1, 0], pts[k:k + 1, 1], heading[k:k + 1], hx[j], hy[j], hr[j], footprint)
        assert abs(m[0] - want[k]) < 1e-9


def test_equal_margins_name_the_first_hazard():
    """Two zones alike (e.g. the same rock marked twice): the lower index is reported, wherever the sample."""
    idx = HazardIndex([5.0, 9.0, 5.0], [5.0, 9.0, 5.0], [1.0, 1.0, 1.0])
    px, py = np.array([5.0, 0.0, 2.0]), np.array([5.0, 0.0, 8.0])
    _, which = idx.margins(px, py, np.array([0.0, 30.0, 200.0]), ROVER.footprint())
    assert which.tolist() == [0, 0, 0]
