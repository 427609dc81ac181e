"""Property tests of wits.simulate and the path sampler (docs/design.md §3, §6, §7).

Translation invariance, monotone classification, span tiling and the
per-leg sampling rule, each checked on generated drives with hypothesis.
"""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import wits
from wits.traverse import sample_path

CELL = 0.1
SEVERITY = {"safe": 0, "risky": 1, "collision": 2}
POSE_COLUMNS = ("z", "pitch_deg", "roll_deg", "tilt_deg", "rocker_left_deg", "rocker_right_deg",
                "bogie_left_deg", "bogie_right_deg", "clearance_m", "wheel_step_m", "wheel_z")
PROPS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@functools.lru_cache(maxsize=None)
def synthetic(seed: int) -> wits.Terrain:
    return wits.Terrain.synthetic(seed=seed, size_m=30.0, cell_size=CELL)


@functools.lru_cache(maxsize=None)
def flat() -> wits.Terrain:
    return wits.Terrain.from_array(np.zeros((300, 300)), cell_size=CELL)


def severity(classes) -> np.ndarray:
    return np.array([SEVERITY[c] for c in classes])


def _off_lattice(v: float) -> bool:
    """Not on a multiple of half a cell (see test_translation_at_exact_cell_edges)."""
    return abs(v / (CELL / 2) - round(v / (CELL / 2))) > 1e-6


inner = st.floats(3.0, 27.0).filter(_off_lattice)  # the whole rover stays on the 30 m patch
point = st.tuples(inner, inner)
waypoints = st.lists(point, min_size=2, max_size=5)
hazard = st.builds(lambda x, y, r: {"x": x, "y": y, "radius": r},
                   st.floats(-2.0, 32.0), st.floats(-2.0, 32.0), st.floats(0.05, 3.0))
hazards = st.lists(hazard, min_size=1, max_size=8)
grid_offset = st.tuples(st.integers(-5000, 5000), st.integers(-5000, 5000)).map(lambda k: (k[0] * CELL, k[1] * CELL))
any_offset = st.tuples(st.floats(-1e4, 1e4), st.floats(-1e4, 1e4))


def _distinct(wps) -> bool:
    return all(math.dist(a, b) > 1e-3 for a, b in zip(wps, wps[1:]))


# -- translation invariance ---------------------------------------------------
def _shifted_run(seed, wps, zones, offset, mode):
    base = synthetic(seed)
    dx, dy = offset
    moved = wits.Terrain.from_array(base.z, cell_size=CELL, origin=(base.origin[0] + dx, base.origin[1] + dy))
    ref = wits.simulate(base, "m2020", wps, zones, step=0.1, mode=mode)
    out = wits.simulate(moved, "m2020", [(x + dx, y + dy) for x, y in wps],
                        [{**h, "x": h["x"] + dx, "y": h["y"] + dy} for h in zones], step=0.1, mode=mode)
    return ref, out


def _assert_same(ref, out, dx, dy, angle_tol, length_tol):
    a, b = ref.samples, out.samples
    np.testing.assert_allclose(b.x - dx, a.x, atol=length_tol, rtol=0)
    np.testing.assert_allclose(b.y - dy, a.y, atol=length_tol, rtol=0)
    np.testing.assert_allclose(b.s, a.s, atol=length_tol, rtol=0)
    np.testing.assert_allclose(b.heading_deg, a.heading_deg, atol=angle_tol, rtol=0)
    for name in POSE_COLUMNS:
        tol = angle_tol if name.endswith("_deg") else length_tol
        np.testing.assert_allclose(b[name], a[name], atol=tol, rtol=0, equal_nan=True, err_msg=name)
    np.testing.assert_array_equal(b.flags, a.flags)
    np.testing.assert_allclose(b.margin_m, a.margin_m, atol=length_tol, rtol=0)
    np.testing.assert_array_equal(b.hazard_class, a.hazard_class)
    np.testing.assert_array_equal(b.nearest_hazard, a.nearest_hazard)
    assert [c for *_, c in out.segments] == [c for *_, c in ref.segments]
    np.testing.assert_allclose([s[:2] for s in out.segments], [s[:2] for s in ref.segments], atol=length_tol)
    x0, y0, x1, y1 = 0.0, 0.0, 30.0, 30.0
    for h_ref, h_out in zip(ref.hazards, out.hazards):
        if min(abs(h_ref.x - x0), abs(h_ref.x - x1), abs(h_ref.y - y0), abs(h_ref.y - y1)) < 1e-6:
            continue  # on the terrain's outer edge rounding decides whether it is inside
        assert (h_ref.z is None) == (h_out.z is None)
        if h_ref.z is not None:
            assert abs(h_ref.z - h_out.z) < length_tol


@PROPS
@given(seed=st.integers(0, 2), wps=waypoints, zones=hazards, offset=st.one_of(grid_offset, any_offset))
def test_translation_changes_nothing_small_angle(seed, wps, zones, offset):
    assume(_distinct(wps))
    ref, out = _shifted_run(seed, wps, zones, offset, "small_angle")
    assert np.isfinite(ref.samples.pitch_deg).all()  # the drive really is on the terrain
    _assert_same(ref, out, *offset, angle_tol=1e-9, length_tol=1e-9)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2), wps=waypoints, zones=hazards, offset=st.one_of(grid_offset, any_offset))
def test_translation_changes_nothing_exact(seed, wps, zones, offset):
    assume(_distinct(wps))
    ref, out = _shifted_run(seed, wps, zones, offset, "exact")
    # The exact solver iterates to a tolerance, so it agrees only to that tolerance.
    _assert_same(ref, out, *offset, angle_tol=1e-6, length_tol=1e-8)


def test_translation_to_utm_scale_coordinates():
    """At easting/northing ~1e6 m float64 keeps ~1e-10 m; results move only that much."""
    wps = [(4.0, 5.0), (20.0, 12.0), (25.0, 25.0), (8.0, 24.0)]
    zones = [{"x": 12.0, "y": 9.0, "radius": 1.0}, {"x": 22.0, "y": 20.0, "radius": 0.4}]
    ref, out = _shifted_run(1, wps, zones, (345_678.9, 4_123_456.7), "small_angle")
    _assert_same(ref, out, 345_678.9, 4_123_456.7, angle_tol=1e-6, length_tol=1e-8)


@pytest.mark.parametrize("offset", [(k * CELL, -j * CELL) for k, j in ((1, 0), (3, 7), (9, 2), (123, 45))])
def test_translation_at_exact_cell_edges(offset):
    """Round waypoints on axis-aligned legs put belly samples exactly on cell edges.

    clearance_m reads the terrain's local maximum by *nearest cell*, so it is a
    step function of position; exactly on an edge, the last bit of the shifted
    coordinate picks the cell (seen: 2 cm). Everything bilinear is unaffected.
    """
    ref, out = _shifted_run(0, [(3.0, 3.0), (3.0, 4.0), (6.0, 4.0)], [{"x": 10.0, "y": 10.0, "radius": 1.0}],
                            offset, "small_angle")
    a, b = ref.samples, out.samples
    for name in POSE_COLUMNS:
        if name != "clearance_m":
            np.testing.assert_allclose(b[name], a[name], atol=1e-9, rtol=0, err_msg=name)
    np.testing.assert_allclose(b.clearance_m, a.clearance_m, atol=0.05, rtol=0)  # one cell of relief at most
    np.testing.assert_array_equal(b.hazard_class, a.hazard_class)


# -- classification is monotone in the two distances ---------------------------
distances = st.tuples(st.floats(-1.0, 2.0), st.floats(0.01, 2.0), st.floats(0.0, 2.0), st.floats(0.0, 1.0))


@PROPS
@given(wps=waypoints, zones=hazards, d=distances)
def test_classification_monotone_in_distances(wps, zones, d):
    assume(_distinct(wps))
    collision, gap, more_safe, frac = d
    safe = collision + gap

    def run(s, c):
        return wits.simulate(flat(), "m2020", wps, zones, step=0.2, safe_distance=s, collision_distance=c).samples

    base = run(safe, collision)
    m, sev = base.margin_m, severity(base.hazard_class)
    # The class is the rule of docs/design.md §6, ordered safe < risky < collision.
    np.testing.assert_array_equal(sev, np.where(m > safe, 0, np.where(m > collision, 1, 2)))
    wider = run(safe + more_safe, collision)
    higher_collision = collision + frac * gap * 0.999  # stays below safe_distance
    raised = run(safe, higher_collision)
    for other in (wider, raised):
        np.testing.assert_array_equal(other.margin_m, m)  # margins do not depend on the distances
        assert (severity(other.hazard_class) >= sev).all()


# -- spans tile the path ------------------------------------------------------
@PROPS
@given(seed=st.integers(0, 2), wps=waypoints, zones=hazards, step=st.floats(0.05, 1.5))
def test_spans_tile_the_path_and_match_samples(seed, wps, zones, step):
    assume(_distinct(wps))
    r = wits.simulate(synthetic(seed), "m2020", wps, zones, step=step)
    s, cls = r.samples.s, r.samples.hazard_class
    total = sum(math.dist(a, b) for a, b in zip(wps, wps[1:]))
    spans = r.segments
    assert spans[0][0] == 0.0
    assert math.isclose(spans[-1][1], total, rel_tol=1e-12, abs_tol=1e-9)
    for (a0, a1, ca), (b0, _, cb) in zip(spans, spans[1:]):
        assert b0 == a1, "gap or overlap between spans"
        assert ca != cb, "equal neighbours must merge"
    assert all(a < b for a, b, _ in spans)
    for si, ci in zip(s, cls):
        holders = [c for a, b, c in spans if a <= si <= b]
        if len(holders) == 1:          # a sample exactly on a boundary is left out
            assert holders[0] == ci
    covered = sum(r.summary[f"{c}_m"] for c in SEVERITY)
    assert math.isclose(covered, total, rel_tol=1e-9, abs_tol=1e-9)


# -- path sampling ------------------------------------------------------------
wide = st.tuples(st.floats(-50.0, 50.0), st.floats(-50.0, 50.0))


@st.composite
def paths_with_repeats(draw):
    pts = [draw(wide)]
    for _ in range(draw(st.integers(1, 6))):
        pts.append(pts[-1] if draw(st.integers(0, 3)) == 0 else draw(wide))  # some repeated clicks
    return pts


@settings(max_examples=50, deadline=None)
@given(wps=paths_with_repeats(), step=st.floats(0.05, 7.0))
def test_path_sampling_rule(wps, step):
    legs = [(a, b) for a, b in zip(wps, wps[1:]) if a != b]
    assume(legs and all(math.dist(a, b) > 1e-6 for a, b in legs))
    p = sample_path(wps, step)
    idx = 0
    for k, (a, b) in enumerate(legs):
        length = math.dist(a, b)
        n = int(np.sum(p.leg[:-1] == k))
        # ceil(L / step) intervals (the sampler forgives L/step exceeding an integer by < 1e-9)
        assert n in {max(math.ceil(length / step), 1), max(math.ceil(length / step - 1e-9), 1)}
        assert (p.x[idx], p.y[idx]) == a                  # each waypoint is a sample, once
        heading = math.degrees(math.atan2(b[0] - a[0], b[1] - a[1])) % 360.0
        heading = 0.0 if heading >= 360.0 else heading  # headings lie in [0, 360)
        np.testing.assert_allclose(p.heading_deg[idx:idx + n], heading, atol=1e-9)
        idx += n
    assert idx == len(p.s) - 1
    assert (p.x[-1], p.y[-1]) == legs[-1][1]
    last = legs[-1]
    last_heading = math.degrees(math.atan2(last[1][0] - last[0][0], last[1][1] - last[0][1])) % 360.0
    assert math.isclose(p.heading_deg[-1], 0.0 if last_heading >= 360.0 else last_heading, abs_tol=1e-9)
    spacing = np.hypot(np.diff(p.x), np.diff(p.y))
    assert (spacing <= step * (1 + 1e-9) + 1e-9).all()
    assert (spacing > 0).all(), "shared waypoints must not repeat"
    np.testing.assert_allclose(np.diff(p.s), spacing, atol=1e-9)
    assert p.s[0] == 0.0
    assert math.isclose(p.s[-1], sum(math.dist(a, b) for a, b in legs), rel_tol=1e-12, abs_tol=1e-9)
    assert ((p.heading_deg >= 0) & (p.heading_deg <= 360)).all()  # [0, 360) itself: see the test below


@settings(max_examples=30, deadline=None)
@given(wps=waypoints, step=st.floats(0.05, 2.0))
def test_simulate_uses_the_sampled_path(wps, step):
    assume(_distinct(wps))
    p = sample_path(wps, step)
    r = wits.simulate(flat(), "m2020", wps, step=step)
    for name in ("s", "x", "y", "heading_deg", "leg"):
        np.testing.assert_array_equal(r.samples[name], getattr(p, name))


def test_heading_is_reported_in_0_to_360_exclusive():
    """A leg pointing due north up to float rounding is heading 0, never 360.

    ``0.1 + 0.2`` is 0.30000000000000004, so this leg has dx = -5.6e-17 and
    ``degrees(atan2(dx, dy)) % 360.0`` rounds to exactly 360.0.
    """
    p = sample_path([(0.1 + 0.2, 0.0), (0.3, 10.0)], step=1.0)
    assert ((p.heading_deg >= 0.0) & (p.heading_deg < 360.0)).all(), p.heading_deg[:3]
    moved = wits.Terrain.from_array(np.zeros((300, 300)), cell_size=CELL, origin=(-15.0, 15.0))
    r = wits.simulate(moved, "m2020", [(0.1 + 0.2, -5.0), (0.3, 5.0)], step=1.0)
    assert ((r.samples.heading_deg >= 0.0) & (r.samples.heading_deg < 360.0)).all(), r.samples.heading_deg[:3]


def test_ground_z_is_the_terrain_under_the_body_beside_its_height():
    """On a plane 2.5 m up, the body origin is the m2020's pivot height (0.893 m, docs/design.md §3.5)
    above ``ground_z``; on a tilted plane ``ground_z`` is the plane's own height at (x, y), and it is
    NaN where the path leaves the terrain."""
    flat = wits.Terrain.from_array(np.full((120, 120), 2.5), cell_size=0.1)
    r = wits.simulate(flat, "m2020", [(3, 6), (9, 6)], step=0.5)
    assert np.allclose(r.samples.ground_z, 2.5)
    assert np.allclose(r.samples.z - r.samples.ground_z, 0.893, atol=1e-3)
    x = np.arange(150) * 0.1 + 0.05
    tilted = wits.Terrain.from_array(np.tile(0.1 * x, (150, 1)), cell_size=0.1)
    r = wits.simulate(tilted, "m2020", [(3, 5), (11, 9)], step=0.25)
    assert np.allclose(r.samples.ground_z, 0.1 * r.samples.x, atol=1e-9)
    off = wits.simulate(flat, "m2020", [(6, 6), (11.9, 6), (14, 6)], step=0.5)
    outside = off.samples.x > flat.bounds[2]
    assert outside.any() and np.isnan(off.samples.ground_z[outside]).all()
