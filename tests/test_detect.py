"""Automatic hazard detection (wits.detect_hazards) on terrains whose hazards are known by construction.

The test terrain is built here, not by wits: a gentle plane with a smooth undulation and 5 mm
noise, rocks (half-ellipsoids) of known centre, radius and height from a seeded RNG, a fresh
crater with a 45° wall and a 0.7 m high mesa with vertical edges. Rocks are drawn either well
above the rover's rock threshold (1.2-3 x) or well below it (0.25-0.6 x); none in between,
where a detector may rightly go either way.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import wits
from wits.detect import hazard_maps
from wits.detect.maps import Windows, block_measures

CELL = 0.1
SIZE = 60.0
M2020 = wits.rovers.get("m2020")
ROCK_THRESHOLD = 0.5 * 0.525  # default: half the 0.525 m wheel diameter
CRATER = (45.0, 15.0, 4.0, 1.6, 0.4)  # x, y, rim radius, floor depth below the plain, rim height
MESA = (10.0, 42.0, 25.0, 52.0, 0.7)  # x0, y0, x1, y1, height


def grid(n=int(SIZE / CELL)):
    x = (np.arange(n) + 0.5) * CELL
    y = n * CELL - (np.arange(n) + 0.5) * CELL  # row 0 is north
    return np.meshgrid(x, y)


def place_rocks(rng, count):
    """Rock centres at least 4 m apart, clear of the crater, the mesa and the borders."""
    cx, cy, R = CRATER[:3]
    x0, y0, x1, y1 = MESA[:4]
    rocks = []
    while len(rocks) < count:
        x, y = rng.uniform(3, SIZE - 3, 2)
        near_mesa = x0 - 3 < x < x1 + 3 and y0 - 3 < y < y1 + 3
        if near_mesa or math.hypot(x - cx, y - cy) < R + 4 or any(math.hypot(x - a, y - b) < 4 for a, b, *_ in rocks):
            continue
        above = len(rocks) % 3 != 2  # two of three above the threshold
        height = ROCK_THRESHOLD * (rng.uniform(1.2, 3.0) if above else rng.uniform(0.25, 0.6))
        rocks.append((x, y, height / rng.uniform(0.9, 1.2), height, above))  # radius ~ height (h/D ~ 0.5)
    return rocks


def known_terrain(seed=7, count=45):
    rng = np.random.default_rng(seed)
    x, y = grid()
    z = np.tan(np.radians(3)) * x + 0.15 * np.sin(2 * np.pi * x / 17) * np.cos(2 * np.pi * y / 23)
    z += rng.normal(0, 0.005, z.shape)
    cx, cy, R, depth, rim = CRATER
    r = np.hypot(x - cx, y - cy)
    z += np.where(r < R, -depth + (depth + rim) * (r / R) ** 2, rim * np.exp(-(r - R) / 0.6))
    x0, y0, x1, y1, h = MESA
    z += np.where((x > x0) & (x < x1) & (y > y0) & (y < y1), h, 0.0)
    rocks = place_rocks(rng, count)
    for rx, ry, radius, height, _ in rocks:
        z += height * np.sqrt(np.maximum(1 - ((x - rx) ** 2 + (y - ry) ** 2) / radius**2, 0))
    return wits.Terrain.from_array(z, cell_size=CELL), rocks


HALF_WINDOW = 2.9 / 2  # a rover-sized window's measures (slope, roughness) see a feature this far away


def on_crater(s):
    """The suggestion's circle reaches the crater or comes within half a window of its rim."""
    cx, cy, R = CRATER[:3]
    return math.hypot(s.x - cx, s.y - cy) <= R + HALF_WINDOW + s.radius


def mesa_distance(px, py):
    """Distance from a point to the mesa's outline."""
    x0, y0, x1, y1 = MESA[:4]
    dx, dy = max(x0 - px, 0, px - x1), max(y0 - py, 0, py - y1)
    if dx or dy:
        return math.hypot(dx, dy)
    return min(px - x0, x1 - px, py - y0, y1 - py)


def covered(px, py, suggestions, tol=0.3):
    return any(math.hypot(px - s.x, py - s.y) <= s.radius + tol for s in suggestions)


@pytest.fixture(scope="module")
def detected():
    terrain, rocks = known_terrain()
    return terrain, rocks, wits.detect_hazards(terrain, M2020)


def test_finds_the_known_rocks_crater_rim_and_mesa_edges(detected):
    terrain, rocks, found = detected
    tol = 0.3
    big = [r for r in rocks if r[4]]
    small = [r for r in rocks if not r[4]]

    def matches(s, rock):
        return math.hypot(s.x - rock[0], s.y - rock[1]) <= rock[2] + tol

    # A suggestion is right if it is on a rock above the threshold, or its circle comes within half a
    # rover-sized window of the crater or the mesa's edge (their hazardous bands come in several pieces).
    true = [s for s in found if on_crater(s) or mesa_distance(s.x, s.y) <= s.radius + HALF_WINDOW
            or any(matches(s, r) for r in big)]
    recall = sum(any(matches(s, r) for s in found) for r in big) / len(big)
    precision = len(true) / len(found)
    false_small = [r for r in small if any(matches(s, r) for s in found)]
    report = (f"rocks above threshold: {len(big)}, recall {recall:.3f}; suggestions: {len(found)}, "
              f"precision {precision:.3f}; rocks below threshold reported: {len(false_small)} of {len(small)}")
    print("\n" + report)
    assert recall >= 0.9, report
    assert precision >= 0.9, report
    assert not false_small, report
    cx, cy, R = CRATER[:3]
    rim = [(cx + R * math.cos(a), cy + R * math.sin(a)) for a in np.linspace(0, 2 * np.pi, 72, endpoint=False)]
    rim_cover = np.mean([covered(px, py, found) for px, py in rim])
    x0, y0, x1, y1 = MESA[:4]
    edge = [(x, y) for x in np.arange(x0, x1, 0.5) for y in (y0, y1)] + \
           [(x, y) for y in np.arange(y0, y1, 0.5) for x in (x0, x1)]
    edge_cover = np.mean([covered(px, py, found) for px, py in edge])
    print(f"crater rim covered: {rim_cover:.3f}; mesa edge covered: {edge_cover:.3f}")
    assert rim_cover >= 0.9 and edge_cover >= 0.9, (rim_cover, edge_cover)


def test_each_suggestion_says_why_with_a_value_over_its_threshold(detected):
    terrain, rocks, found = detected
    limits = {"rock": ROCK_THRESHOLD, "step": 0.525, "slope": 30.0, "rough": (0.60 - 0.15) / 3}
    units = {"rock": " m", "step": " m", "slope": "°", "rough": " m"}
    for s in found:
        assert s.value > limits[s.kind], s
        assert s.comment.startswith(s.kind + " ") and s.comment.split(",")[0].endswith(units[s.kind]), s
        assert s.z == pytest.approx(terrain.height_at(s.x, s.y)), s
        # At most a piece of the rover-sized grid (its diagonal) plus half a cell's diagonal.
        assert 0 < s.radius <= math.sqrt(2) * 2.785 + 0.0708, s
    assert any(s.kind == "rock" for s in found) and any(s.kind in ("slope", "step") for s in found)
    # A rock's suggestion reports its height less its own pull on the plane fitted around it: the
    # half-ellipsoid's volume 2/3 pi a^2 h spread over the 29 x 29 cell (2.9 m) window.
    for rx, ry, a, h, above in rocks:
        if above:
            s = min(found, key=lambda s: math.hypot(s.x - rx, s.y - ry))
            expected = h - 2 / 3 * math.pi * a**2 * h / 2.9**2
            assert s.kind == "rock" and s.value == pytest.approx(expected, abs=0.03), (s, h, expected)
            assert math.hypot(s.x - rx, s.y - ry) < 0.15


def plane(slope_deg, azimuth_deg=30.0, n=200, holes=False):
    x, y = grid(n)
    gx, gy = np.tan(np.radians(slope_deg)) * np.array([math.sin(math.radians(azimuth_deg)),
                                                       math.cos(math.radians(azimuth_deg))])
    z = 100.0 + gx * x + gy * y
    if holes:
        rng = np.random.default_rng(3)
        z[np.hypot(x - 6, y - 7) < 1.5] = np.nan                     # a round hole
        z[120:130, 20:180] = np.nan                                  # a gap across the scan
        z[rng.random(z.shape) < 0.02] = np.nan                       # scattered dropouts
        z[:, :5] = np.nan                                            # a nodata border
    return wits.Terrain.from_array(z, cell_size=CELL, origin=(0.0, n * CELL))


@pytest.mark.parametrize("holes", [False, True])
def test_a_plane_below_the_slope_limit_gives_nothing_and_above_it_is_a_slope(holes):
    assert wits.detect_hazards(plane(25.0, holes=holes), M2020) == []
    maps = hazard_maps(plane(25.0, holes=holes), M2020)
    valid = np.isfinite(plane(25.0, holes=holes).z)
    assert np.isfinite(maps.slope_deg[valid]).all() and np.isnan(maps.slope_deg[~valid]).all()
    assert np.allclose(maps.slope_deg[valid], 25.0, atol=1e-3)
    assert np.allclose(maps.roughness_m[valid], 0.0, atol=1e-4) and np.allclose(maps.rock_m[valid], 0.0, atol=1e-4)
    steep = plane(36.0, azimuth_deg=0.0, holes=holes)
    found = wits.detect_hazards(steep, M2020)
    assert found and {s.kind for s in found} == {"slope"}
    assert all(s.comment == "slope 36°" and s.value == pytest.approx(36.0, abs=1e-3) for s in found)
    x, y = grid(200)
    ok = np.isfinite(steep.z)
    assert all(covered(px, py, found, tol=0.0) for px, py in zip(x[ok][::97], y[ok][::97]))


def test_nodata_makes_no_hazard_and_a_rock_beside_a_hole_is_still_found():
    x, y = grid(300)
    z = np.zeros_like(x)
    z[np.hypot(x - 10, y - 10) < 3] = np.nan
    z[40:60, :] = np.nan
    z[:, 250:] = np.nan
    terrain = wits.Terrain.from_array(z, cell_size=CELL)
    assert wits.detect_hazards(terrain, M2020) == []
    z[np.hypot(x - 14, y - 10) < 0.3] = 0.4  # a 0.4 m block 0.7 m from the hole's edge
    found = wits.detect_hazards(wits.Terrain.from_array(z, cell_size=CELL), M2020)
    assert len(found) == 1 and found[0].kind == "rock", found
    assert math.hypot(found[0].x - 14, found[0].y - 10) < 0.1 and found[0].value == pytest.approx(0.4, abs=0.03)


def test_thresholds_come_from_the_rover_and_can_be_changed():
    t = wits.detect.Thresholds.for_rover(M2020)
    # By hand from the m2020 preset: the footprint spans the axles ±1 wheel radius (2.260 m + 0.525 m)
    # and 2 x (2.369 / 2 + 0.40 / 2) = 2.769 m across; the belly sits 0.60 m up, the warning is at 0.15 m.
    assert t.window_m == pytest.approx(2.785, abs=1e-6)
    assert (t.step_m, t.slope_deg, t.rock_m) == (0.525, 30.0, 0.2625)
    assert t.roughness_m == pytest.approx(0.15)
    osr = wits.detect.Thresholds.for_rover(wits.rovers.get("osr"))
    assert osr.step_m == 0.15 and osr.rock_m == pytest.approx(0.075)
    x, y = grid(200)
    z = np.where(x > 10, 0.4, 0.0)  # a straight 0.4 m step, under m2020's one-wheel limit
    terrain = wits.Terrain.from_array(z, cell_size=CELL)
    assert not [s for s in wits.detect_hazards(terrain, M2020) if s.kind == "step"]
    found = wits.detect_hazards(terrain, M2020, step_m=0.3, rock_fraction=5, roughness_m=1)
    assert found and {s.kind for s in found} == {"step"} and all(abs(s.x - 10) < 0.5 for s in found)
    assert all(s.value == pytest.approx(0.4, abs=1e-6) for s in found)
    # Pieces no wider than the rover-sized window cover the whole 20 m edge.
    assert all(s.radius <= 1.5 * 2.785 for s in found)
    assert all(covered(10.0, py, found, tol=0.0) for py in np.arange(0.5, 20, 0.5))


def test_a_region_limits_the_search_and_agrees_with_the_whole_terrain(detected):
    terrain, rocks, found = detected
    box = (30.0, 30.0, 58.0, 58.0)
    inside = [s for s in found if box[0] + 3 < s.x < box[2] - 3 and box[1] + 3 < s.y < box[3] - 3]
    part = wits.detect_hazards(terrain, M2020, region=box)
    assert part and all(box[0] - 1 <= s.x <= box[2] + 1 and box[1] - 1 <= s.y <= box[3] + 1 for s in part)
    assert inside
    for s in inside:  # away from the box's edges, the same suggestion
        twin = min(part, key=lambda p: math.hypot(p.x - s.x, p.y - s.y))
        assert twin.comment == s.comment and math.hypot(twin.x - s.x, twin.y - s.y) < 1e-6, (s, twin)
        assert twin.radius == pytest.approx(s.radius)


def test_tiles_with_halos_give_the_maps_of_one_pass():
    rng = np.random.default_rng(5)
    z = np.cumsum(rng.normal(0, 0.01, (600, 2100)), axis=1) + rng.normal(0, 0.02, (600, 2100))
    z[rng.random(z.shape) < 0.01] = np.nan
    terrain = wits.Terrain.from_array(z, cell_size=CELL)
    maps = hazard_maps(terrain, M2020)  # 1.3 M cells: 2 x 5 tiles with their halos
    whole = block_measures(terrain.z, terrain.resolution, Windows(plane=(29, 29), step=(7, 7)))
    for name, expected in whole.items():
        assert np.allclose(getattr(maps, name), expected, atol=2e-5, equal_nan=True), name


@pytest.mark.parametrize("kwargs, field", [
    ({"step_m": -1}, "step_m"), ({"slope_deg": 95}, "slope_deg"), ({"roughness_m": float("nan")}, "roughness_m"),
    ({"rock_fraction": 0}, "rock_fraction"), ({"window_m": float("inf")}, "window_m"),
    ({"window_m": 500}, "window_m"), ({"step_m": "high"}, "step_m"),
    ({"region": (1, 1, 99, 5)}, "region"), ({"region": (5, 5, 1, 9)}, "region"), ({"region": (1, 2, 3)}, "region"),
    ({"region": (0, 0, float("nan"), 1)}, "region"),
])
def test_bad_input_names_its_field(kwargs, field):
    with pytest.raises(wits.InputError) as err:
        wits.detect_hazards(plane(5.0, n=50), M2020, **kwargs)
    assert err.value.field == field


def test_an_unknown_rover_names_the_rover():
    with pytest.raises(wits.InputError) as err:
        wits.detect_hazards(plane(5.0, n=50), "curiosity-2")
    assert err.value.field == "rover"


def test_finds_the_rocks_the_synthetic_generator_placed():
    """On wits' own synthetic Mars (fractal ground, craters, a rock population) for the small MER
    rover, whose rock threshold (0.13 m) many of the generated rocks exceed. The generator's ground
    truth is its list of stamped rocks and craters; a suggestion is right if it lies on a rock at least
    0.8 x the threshold tall or within half a window of a crater."""
    terrain = wits.Terrain.synthetic(seed=1, size_m=60.0, cell_size=CELL)
    mer = wits.rovers.get("mer")
    t = wits.detect.Thresholds.for_rover(mer)
    found = wits.detect_hazards(terrain, mer)
    rocks, craters = terrain.features.rocks, terrain.features.craters

    def on_rock(s, i):
        return math.hypot(s.x - rocks.x[i], s.y - rocks.y[i]) <= rocks.diameter[i] / 2 + 0.3

    tall = np.flatnonzero(rocks.height >= 1.2 * t.rock_m)
    rock_like = np.flatnonzero(rocks.height >= 0.8 * t.rock_m)
    recall = np.mean([any(on_rock(s, i) for s in found) for i in tall])
    right = [s for s in found if any(on_rock(s, i) for i in rock_like)
             or np.any(np.hypot(s.x - craters.x, s.y - craters.y) <= craters.diameter / 2 + t.window_m / 2 + s.radius)]
    precision = len(right) / len(found)
    report = (f"synthetic seed 1, MER: {tall.size} rocks >= 1.2 x {t.rock_m:.2f} m, recall {recall:.3f}; "
              f"{len(found)} suggestions, precision {precision:.3f}")
    print("\n" + report)
    assert recall >= 0.9 and precision >= 0.9, report


def test_the_maps_agree_with_direct_least_squares_and_scipy_filters():
    """Per cell, against an explicit least-squares fit over the window's valid cells (np.linalg.lstsq)
    and the step against scipy's maximum and minimum filters; anisotropic cells, nodata, borders."""
    from scipy.ndimage import maximum_filter, minimum_filter

    rng = np.random.default_rng(11)
    dx, dy = 0.1, 0.2
    z = np.cumsum(rng.normal(0, 0.05, (70, 90)), axis=0) + rng.normal(0, 0.03, (70, 90))
    z[rng.random(z.shape) < 0.05] = np.nan
    z[30:36, 40:47] = np.nan
    windows = Windows(plane=(9, 13), step=(3, 5))
    maps = block_measures(z, (dx, dy), windows)
    valid = np.isfinite(z)
    hi = maximum_filter(np.where(valid, z, -np.inf), size=(3, 5), mode="nearest")
    lo = minimum_filter(np.where(valid, z, np.inf), size=(3, 5), mode="nearest")
    assert np.allclose(maps["step_m"], np.where(valid, hi - lo, np.nan), atol=1e-5, equal_nan=True)
    cells = [(0, 0), (69, 89), (0, 45), (35, 0), (29, 43), (36, 47), (50, 60)] + \
        [tuple(rng.integers(0, (70, 90))) for _ in range(40)]
    for i, j in cells:
        if not valid[i, j]:
            assert np.isnan(maps["slope_deg"][i, j]) and np.isnan(maps["step_m"][i, j])
            continue
        rows = slice(max(i - 4, 0), min(i + 5, 70))
        cols = slice(max(j - 6, 0), min(j + 7, 90))
        ii, jj = np.mgrid[rows, cols]
        ok = valid[rows, cols]
        if ok.sum() < 0.25 * 9 * 13:  # too few valid cells for a fit
            assert np.isnan(maps["slope_deg"][i, j])
            continue
        design = np.column_stack([np.ones(ok.sum()), jj[ok] * dx, ii[ok] * dy])
        coef, *_ = np.linalg.lstsq(design, z[rows, cols][ok], rcond=None)
        residual = z[rows, cols][ok] - design @ coef
        assert maps["slope_deg"][i, j] == pytest.approx(np.degrees(np.arctan(np.hypot(*coef[1:]))), abs=1e-3)
        assert maps["roughness_m"][i, j] == pytest.approx(np.sqrt(np.mean(residual**2)), abs=1e-4)
        assert maps["rock_m"][i, j] == pytest.approx(z[i, j] - coef @ [1, j * dx, i * dy], abs=1e-4)


@pytest.mark.parametrize("window_m", [5e-324, 1e-9])
def test_a_window_below_a_cell_cuts_like_one_cell(window_m):
    """A window narrower than a cell is analysed over three cells, and cut into one-cell pieces, as a one-cell
    window is (found by the API fuzzing: 5e-324 m was an OverflowError, a 500)."""
    z = np.zeros((80, 80))
    z[40:43, 40:43] = 0.4
    terrain = wits.Terrain.from_array(z, cell_size=CELL)
    tiny = wits.detect_hazards(terrain, "m2020", window_m=window_m)
    assert tiny and tiny == wits.detect_hazards(terrain, "m2020", window_m=CELL)


def test_a_limit_keeps_the_most_severe_and_counts_them_all():
    """Thresholds far below the rover's flag every cell of a rough DEM: the API keeps the most severe
    (found by the API fuzzing: a 5e-324 m window made 471,969 suggestion objects of a 1000² DEM in 14 s,
    to return 5000 of them)."""
    from wits.detect.hazards import find_hazards

    z = np.random.default_rng(3).normal(0.0, 0.05, (60, 60))
    terrain = wits.Terrain.from_array(z, cell_size=CELL)
    tiny = dict(step_m=1e-6, slope_deg=1e-6, roughness_m=1e-6, rock_fraction=1e-6, window_m=1e-9)
    everything = wits.detect_hazards(terrain, "m2020", **tiny)
    kept, total = find_hazards(terrain, "m2020", limit=25, **tiny)
    assert total == len(everything) > 1000
    assert kept == everything[:25]
    assert find_hazards(terrain, "m2020", **tiny) == (everything, total)


def test_progress_comes_band_by_band_and_what_it_raises_stops_the_search():
    z = np.zeros((1300, 1300))
    z[100, 100] = z[1200, 1200] = 0.4  # a rock in the first band of tiles and one in the last
    terrain = wits.Terrain.from_array(z, cell_size=0.1)
    seen = []
    found, total = wits.detect.hazards.find_hazards(terrain, "m2020", progress=seen.append)
    assert total == 2 and [s.comment for s in found] == ["rock 0.40 m"] * 2
    assert len(seen) >= 3 and seen == sorted(seen) and 0 < seen[0] < seen[-1] <= 1, seen

    class Enough(Exception):
        pass

    calls = []

    def stop_at_the_second(fraction):
        calls.append(fraction)
        if len(calls) == 2:
            raise Enough()

    with pytest.raises(Enough):
        wits.detect.hazards.find_hazards(terrain, "m2020", progress=stop_at_the_second)
    assert len(calls) == 2


def test_detection_tells_its_progress_after_every_tile_not_only_every_band(monkeypatch):
    """A band of 512-cell tiles across a wide DEM is many seconds of work (an 8192-cell band: 16 tiles):
    a job's cancel lands at the next progress call, so one comes after each tile (issue 24 §1)."""
    import wits.detect.hazards as hazards

    tiles_since = []
    real = hazards.block_measures

    def counted(*args, **kwargs):
        tiles_since.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(hazards, "block_measures", counted)
    rng = np.random.default_rng(3)
    wide = wits.Terrain.from_array(rng.normal(0, 0.01, (600, 2600)).astype(np.float32), cell_size=0.1)
    calls = []

    def progress(f):
        calls.append((f, len(tiles_since)))
        tiles_since.clear()

    hazards.find_hazards(wide, "m2020", progress=progress)
    tiles = sum(n for _f, n in calls)
    assert tiles == 2 * 6  # two bands of six tiles
    assert max(n for _f, n in calls) == 1  # never more than one tile between two calls
    fractions = [f for f, _n in calls]
    assert fractions == sorted(fractions) and 0.9 < fractions[-1] <= 0.95
