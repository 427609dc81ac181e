"""Tests of the synthetic Mars-like DEM generator (wits.terrain.synthetic)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from wits.errors import InputError
from wits.terrain.synthetic import SyntheticFeatures, generate

SIZE, CELL = 60.0, 0.1
K, Q = 0.05, 1.79 + 0.152 / 0.05  # Golombek & Rapp (1997) with k = 0.05


@pytest.fixture(scope="module", params=[0, 1, 2])
def patch(request):
    z, feats = generate(request.param, SIZE, CELL)
    return z, feats


def _cell_coords(x, y, size=SIZE, cell=CELL):
    """Fractional (row, col) of world points; cell (i, j) centre is integer."""
    return (size - np.asarray(y)) / cell - 0.5, np.asarray(x) / cell - 0.5


def _window(z, v, u, half):
    """Rows/cols of a square window around fractional (v, u); None at edges."""
    ic, jc = int(np.rint(v)), int(np.rint(u))
    n = z.shape[0]
    if ic - half < 0 or jc - half < 0 or ic + half >= n or jc + half >= n:
        return None
    ii, jj = np.mgrid[ic - half : ic + half + 1, jc - half : jc + half + 1]
    return ic, jc, ii, jj


def test_determinism():
    z1, f1 = generate(5, 30.0, 0.1)
    z2, f2 = generate(5, 30.0, 0.1)
    assert z1.tobytes() == z2.tobytes()
    for name in ("x", "y", "diameter", "depth", "rim_height"):
        assert np.array_equal(getattr(f1.craters, name), getattr(f2.craters, name))
    for name in ("x", "y", "diameter", "height"):
        assert np.array_equal(getattr(f1.rocks, name), getattr(f2.rocks, name))
    z3, f3 = generate(6, 30.0, 0.1)
    assert not np.array_equal(z1, z3)
    assert not np.array_equal(f1.rocks.x[:10], f3.rocks.x[:10])


def test_shape_dtype_contiguity(patch):
    z, feats = patch
    assert z.shape == (600, 600)
    assert z.dtype == np.float32
    assert z.flags.c_contiguous
    assert np.isfinite(z).all()
    assert isinstance(feats, SyntheticFeatures)
    # Ground truth is read-only and inside the patch footprint.
    for cols in (feats.craters, feats.rocks):
        assert not cols.x.flags.writeable
        assert (cols.x >= 0).all() and (cols.x <= SIZE).all()
        assert (cols.y >= 0).all() and (cols.y <= SIZE).all()


def test_non_multiple_size_rounds_cells():
    z, _ = generate(0, 10.04, 0.1)  # 100.4 cells -> 100
    assert z.shape == (100, 100)
    z, feats = generate(0, 3.0, 1.5)  # 2 cells: smallest grid, no craters
    assert z.shape == (2, 2) and len(feats.craters) == 0 and np.isfinite(z).all()


def test_rocks_are_stamped(patch):
    z, feats = patch
    r = feats.rocks
    v, u = _cell_coords(r.x, r.y)
    a = r.diameter / 2
    errors, heights = [], []
    for k in np.flatnonzero(r.diameter >= 2 * CELL):  # resolved rocks only
        win = _window(z, v[k], u[k], int(math.ceil(a[k] / CELL)) + 3)
        if win is None:
            continue
        ic, jc, ii, jj = win
        d = np.hypot(ii - v[k], jj - u[k]) * CELL
        ring = z[ii, jj][(d >= a[k] + 1.5 * CELL) & (d <= a[k] + 2.5 * CELL)]
        # The half-ellipsoid is point-sampled at the nearest cell centre,
        # up to CELL/sqrt(2) off the rock centre: expected cap height there.
        delta = math.hypot(ic - v[k], jc - u[k]) * CELL
        expected = r.height[k] * math.sqrt(1 - (delta / a[k]) ** 2)
        errors.append(z[ic, jc] - np.median(ring) - expected)
        heights.append(r.height[k])
    errors, heights = np.abs(errors), np.array(heights)
    assert len(errors) > 300
    # A ring median equals the centre on any plane; what remains is the
    # curvature of the ground over <= 0.5 m (crater bowls/rims, fractal) and
    # neighbouring rocks: a few cm at worst, ~1 cm typically.
    assert (errors < 0.5 * heights + 0.03).all()
    assert np.mean(errors < 0.1 * heights + 0.02) > 0.95


def test_crater_bowls(patch):
    z, feats = patch
    c = feats.craters
    v, u = _cell_coords(c.x, c.y)
    ratios = []
    for k in np.flatnonzero(c.diameter >= 10 * CELL):
        R = c.diameter[k] / 2
        win = _window(z, v[k], u[k], int(math.ceil(R / CELL)) + 2)
        if win is None:
            continue
        ic, jc, ii, jj = win
        d = np.hypot(ii - v[k], jj - u[k]) * CELL
        rim = np.median(z[ii, jj][np.abs(d - R) <= 0.5 * CELL])
        ratios.append((rim - z[ic, jc]) / c.depth[k])
    ratios = np.array(ratios)
    assert ratios.size >= 4
    # Overlapping craters, rocks and the undulation perturb single craters.
    assert (ratios > 0.5).all()
    assert 0.8 < np.median(ratios) < 1.2


def test_crater_population():
    counts = []
    for seed in range(6):
        _, feats = generate(seed, 100.0, 0.1)
        c = feats.craters
        counts.append(len(c))
        assert (c.diameter >= 2.0).all() and (c.diameter <= 25.0).all()
        dd = c.depth / c.diameter
        assert (dd >= 0.1).all() and (dd <= 0.2).all()
        assert np.allclose(c.rim_height, 0.2 * c.depth)
    assert all(10 <= n <= 40 for n in counts), counts


def test_crater_profile_is_continuous():
    from wits.terrain.synthetic import _crater_profile

    rho = np.linspace(0.0, 3.5, 350_001)
    p = _crater_profile(rho, 0.3, 1.1, 0.2)
    assert np.abs(np.diff(p)).max() < 1e-4  # no jump at rim or ejecta edge
    # No slope kink at the rim (unblended it would give ~3e-5 here); the
    # small kink where the ejecta ends at 3 R (slope 3 h0 / 81) gives ~1e-7.
    assert np.abs(np.diff(p, 2)).max() < 1e-6


def test_rock_distribution(patch):
    _, feats = patch
    r = feats.rocks
    assert (r.diameter >= 0.05).all() and (r.diameter <= 0.5).all()
    hd = r.height / r.diameter
    assert (hd >= 0.4).all() and (hd <= 0.6).all()
    small = np.sum(r.diameter < 0.1)
    mid = np.sum((r.diameter >= 0.1) & (r.diameter < 0.2))
    big = np.sum(r.diameter >= 0.2)
    assert small > mid > big > 0
    frac = np.sum(np.pi * r.diameter**2 / 4) / SIZE**2
    model = K * (math.exp(-Q * 0.05) - math.exp(-Q * 0.5))  # ~0.035
    assert model / 2 < frac < model * 2
    # No rock inside another.
    xy = np.column_stack([r.x, r.y])
    i, j = cKDTree(xy).query_pairs(0.5, output_type="ndarray").T
    dist = np.hypot(*(xy[i] - xy[j]).T)
    assert (dist >= (r.diameter[i] + r.diameter[j]) / 2).all()


def test_slopes(patch):
    z, _ = patch
    gy, gx = np.gradient(z.astype(np.float64), CELL)
    slope = np.degrees(np.arctan(np.hypot(gx, gy)))
    assert np.median(slope) < 15.0
    assert 0.2 < z.std() < 3.0


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"seed": -1}, "seed"),
        ({"seed": 1.5}, "seed"),
        ({"seed": True}, "seed"),
        ({"seed": "3"}, "seed"),
        ({"size_m": 0.0}, "size_m"),
        ({"size_m": -5.0}, "size_m"),
        ({"size_m": float("nan")}, "size_m"),
        ({"size_m": float("inf")}, "size_m"),
        ({"size_m": "100"}, "size_m"),
        ({"cell_size": 0.0}, "cell_size"),
        ({"cell_size": float("nan")}, "cell_size"),
        ({"cell_size": -0.1}, "cell_size"),
        ({"size_m": 0.1, "cell_size": 0.1}, "cell_size"),  # n = 1
        ({"size_m": 2000.0, "cell_size": 0.1}, "cell_size"),  # n = 20000
    ],
)
def test_invalid_inputs(kwargs, field):
    with pytest.raises(InputError) as info:
        generate(**kwargs)
    assert info.value.field == field


def test_large_grid_2048():
    # n = 2048 (204.8 m at 0.1 m); its speed is benchmarks/bench_terrain.py's, not a test's.
    z, feats = generate(11, 204.8, 0.1)
    assert z.shape == (2048, 2048) and z.dtype == np.float32
    assert np.isfinite(z).all()
    assert len(feats.craters) > 20 and len(feats.rocks) > 50_000


# SHA-256 (first 16 hex digits) of z and every feature column, made by the generator before it ran in
# steps (issue 24): the steps must not change a bit of a terrain that plans already use.
DIGESTS = {(1, 20.0, 0.1): "a19ec6511db79e6a", (7, 123.4, 0.3): "d79c46e028cdaaf0",
           (3, 409.6, 0.1): "87dee5ef7173a120", (5, 300.0, 0.1): "411265130d615d82"}


def _digest(z, feats) -> str:
    import dataclasses
    import hashlib

    h = hashlib.sha256(z.tobytes())
    for group in (feats.craters, feats.rocks):
        for field in dataclasses.fields(group):
            h.update(np.ascontiguousarray(getattr(group, field.name)).tobytes())
    return h.hexdigest()[:16]


@pytest.mark.parametrize("args", list(DIGESTS))
def test_generating_in_steps_gives_the_same_bits_as_before(args):
    seen = []
    z, feats = generate(*args, progress=seen.append)
    assert _digest(z, feats) == DIGESTS[args]
    assert seen[-1] == 1.0 and all(a <= b for a, b in zip(seen, seen[1:])) and len(seen) > 5


def test_a_progress_that_raises_stops_the_generation_at_once():
    class Cancelled(Exception):
        pass

    calls = []

    def cancel_at_a_quarter(fraction):
        calls.append(fraction)
        if fraction >= 0.25:
            raise Cancelled

    with pytest.raises(Cancelled):
        generate(seed=2, size_m=409.6, cell_size=0.1, progress=cancel_at_a_quarter)
    assert 0.25 <= calls[-1] < 0.45  # inside the fractal's steps, long before the end
