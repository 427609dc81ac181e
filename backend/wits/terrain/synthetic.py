"""Deterministic Mars-like synthetic DEM: fractal undulation + craters + rocks.

This is the default terrain of wits. Besides the height grid, :func:`generate`
returns the exact list of craters and rocks it stamped, which is the ground
truth for hazard-detection tests.

Grid convention (GDAL): ``z[i, j]`` is the height at the centre of cell
``(i, j)``; row 0 is the northern edge, column 0 the western edge, so the
centre is at ``x = (j + 0.5) * cell_size`` (easting) and
``y = size_m - (i + 0.5) * cell_size`` (northing).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Integral, Real

import numpy as np
from scipy.spatial import cKDTree

from ..errors import InputError
from .fractal import BETA, HURST, LAMBDA_C, RMS_100M, fractal  # noqa: F401 - the undulation's constants, named here too

# Craters: cumulative N(>D) = CRATER_C * area * D^-2, i.e. ~20 craters of
# 2-25 m on 100 m x 100 m: ~1/10 of the empirical equilibrium density
# N ~ 0.1 D^-2 (Gault 1970), a moderately young, landing-site-like surface.
CRATER_C = 0.008
DD_RANGE = (0.1, 0.2)  # depth/diameter: degraded .. fresh (Pike 1977: 0.196)
RIM_PER_DEPTH = 0.2    # Pike 1977 fresh h/d = 0.036/0.196; 0.04 D when fresh
EJECTA_EXTENT = 3.0    # rim decays as (r/R)^-3 out to 3 R (h/27 left: cut)
RIM_BLEND = 0.1        # smooth-min width as a fraction of the slope jump
# Rocks: Golombek & Rapp (1997), cumulative fractional area of rocks with
# diameter >= D is F(D) = k exp(-q D), q = 1.79 + 0.152/k; k = 0.05 is
# typical of the Viking/Pathfinder/MER sites.
ROCK_K = 0.05
ROCK_D_RANGE = (0.05, 0.5)  # m
ROCK_H_PER_D = (0.4, 0.6)   # height/diameter (half-buried boulders ~0.5)
ROCK_BINS = 64
ROCK_RETRIES = 4  # re-place rejected (overlapping) rocks this many times
N_RANGE = (2, 16384)


@dataclass(frozen=True, eq=False)
class Craters:
    """Stamped craters as read-only column arrays (float64, world metres).

    ``x``, ``y``: centre; ``diameter``: rim-crest diameter ``D = 2 R``;
    ``depth``: rim crest to floor (the d of d/D); ``rim_height``: rim crest
    above the pre-impact surface. Both heights are exact values of the
    stamped profile (at ``r = 0`` and ``r = R``), superposed additively on
    the underlying surface (later craters on top of earlier ones).
    """

    x: np.ndarray
    y: np.ndarray
    diameter: np.ndarray
    depth: np.ndarray
    rim_height: np.ndarray

    def __len__(self) -> int:
        return int(self.x.size)


@dataclass(frozen=True, eq=False)
class Rocks:
    """Stamped rocks as read-only column arrays (float64, world metres).

    ``x``, ``y``: centre; ``diameter``: footprint diameter; ``height``: cap
    height above the underlying surface. Footprints never overlap.
    """

    x: np.ndarray
    y: np.ndarray
    diameter: np.ndarray
    height: np.ndarray

    def __len__(self) -> int:
        return int(self.x.size)


@dataclass(frozen=True, eq=False)
class SyntheticFeatures:
    """Ground truth of :func:`generate`: ``craters`` and ``rocks``."""

    craters: Craters
    rocks: Rocks


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=np.float64)
    a.setflags(write=False)
    return a


def _check_positive(value, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, Real):
        raise InputError(f"must be a real number, got {value!r}", field=field)
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise InputError(f"must be finite and > 0, got {value!r}", field=field)
    return value


def _crater_profile(rho: np.ndarray, h0: float, d0: float, k: float) -> np.ndarray:
    """Bowl ``h0 - d0 (1 - rho^2)`` inside, ejecta ``~h0 rho^-3`` outside,
    joined by a polynomial smooth-min (C1) so the rim has no kink."""
    bowl = h0 - d0 * (1.0 - rho**2)
    tail = EJECTA_EXTENT**-3
    # Shifted so the ejecta reaches exactly 0 at EJECTA_EXTENT (continuous).
    ejecta = h0 * (np.maximum(rho, 0.05) ** -3 - tail) / (1.0 - tail)
    ejecta = np.where(rho < EJECTA_EXTENT, ejecta, 0.0)
    w = np.maximum(k - np.abs(bowl - ejecta), 0.0) / k
    return np.minimum(bowl, ejecta) - w * w * k / 4.0


def _craters(rng, z: np.ndarray, cell: float, x0: float, y0: float, L: float, step=None) -> Craters:
    n = z.shape[0]
    d_min, d_max = max(2.0, 10.0 * cell), L / 4.0
    if d_min >= d_max:
        return Craters(*(_frozen(np.empty(0)) for _ in range(5)))
    a, b = d_min**-2, d_max**-2
    count = rng.poisson(CRATER_C * L * L * (a - b))
    diam = (a - rng.random(count) * (a - b)) ** -0.5  # inverse CDF of D^-2
    cx = x0 + rng.random(count) * L
    cy = y0 - rng.random(count) * L
    depth = diam * rng.uniform(*DD_RANGE, count)
    rim = RIM_PER_DEPTH * depth
    # The smooth-min lowers the crest by k/4; pre-raise rim and floor depth
    # so the stamped crest and depth equal the sampled targets exactly.
    kb = RIM_BLEND * (2.0 * depth + 3.0 * rim) / (1.0 - 1.25 * RIM_BLEND)
    h0, d0 = rim + kb / 4.0, depth + kb / 4.0
    for m in range(count):
        if step and m % 64 == 0:
            step(m / count)
        R = diam[m] / 2.0
        u, v = (cx[m] - x0) / cell - 0.5, (y0 - cy[m]) / cell - 0.5
        w = int(math.ceil(EJECTA_EXTENT * R / cell))
        i0, i1 = max(int(v) - w, 0), min(int(v) + w + 2, n)
        j0, j1 = max(int(u) - w, 0), min(int(u) + w + 2, n)
        if i0 >= i1 or j0 >= j1:
            continue
        di = (np.arange(i0, i1) - v)[:, None]
        dj = (np.arange(j0, j1) - u)[None, :]
        rho = np.sqrt(di * di + dj * dj) * (cell / R)
        z[i0:i1, j0:j1] += _crater_profile(rho, h0[m], d0[m], kb[m]).astype(np.float32)
    return Craters(*(_frozen(c) for c in (cx, cy, diam, depth, rim)))


def _rock_diameters(rng, area: float) -> np.ndarray:
    q = 1.79 + 0.152 / ROCK_K
    edges = np.geomspace(*ROCK_D_RANGE, ROCK_BINS + 1)
    lo, hi = edges[:-1], edges[1:]
    frac_area = ROCK_K * (np.exp(-q * lo) - np.exp(-q * hi))
    # Within a narrow bin n(D) ~ D^-2 (the exp is ~flat), whose mean D^2 is
    # exactly lo*hi: expected count = covered area / (pi lo hi / 4).
    counts = rng.poisson(area * frac_area / (math.pi * lo * hi / 4.0))
    lo, hi = np.repeat(lo, counts), np.repeat(hi, counts)
    u = rng.random(lo.size)
    return 1.0 / (1.0 / lo - u * (1.0 / lo - 1.0 / hi))  # inverse CDF of D^-2


def _place_rocks(rng, diam: np.ndarray, x0: float, y0: float, L: float, step=None):
    """Uniform positions, no overlapping footprints; rejected rocks are
    re-placed up to ROCK_RETRIES times (so the size law survives), then
    dropped. Bigger rocks win conflicts, as they dominate the area."""
    order = np.argsort(-diam, kind="stable")
    diam = diam[order]
    xs, ys = np.empty(diam.size), np.empty(diam.size)
    placed = np.zeros(diam.size, bool)
    todo = np.arange(diam.size)
    # No two rocks farther apart than two of the biggest radii overlap (the
    # margin: a tree's distance may round differently from np.hypot's).
    reach = diam.max(initial=0.0) * (1.0 + 1e-9)
    settled = []  # per attempt: its tree, its rocks, which of them it placed
    step = step or (lambda fraction: None)
    for attempt in range(ROCK_RETRIES + 1):
        if todo.size == 0:
            break
        fraction = attempt / (ROCK_RETRIES + 1)
        step(fraction)
        xs[todo] = x0 + rng.random(todo.size) * L
        ys[todo] = y0 - rng.random(todo.size) * L
        # Position in idx is the priority: already placed rocks first (they
        # never conflict with each other, so they are never dropped), then
        # the candidates, biggest first.
        done = np.flatnonzero(placed)
        idx = np.concatenate([done, todo])
        tree = cKDTree(np.column_stack([xs[todo], ys[todo]]))
        step(fraction)
        p, c = _rivals(tree, todo, done, settled, reach)  # p < c: p has the priority
        dx, dy = xs[idx[p]] - xs[idx[c]], ys[idx[p]] - ys[idx[c]]
        hit = np.hypot(dx, dy) < (diam[idx[p]] + diam[idx[c]]) / 2.0
        p, c = p[hit], c[hit]
        alive = np.ones(idx.size, bool)
        # Parallel greedy: a rock with no live higher-priority rival is kept
        # for sure and knocks out its lower-priority rivals; repeat.
        while True:
            step(fraction)  # the same fraction: a place where a cancel may land
            live = alive[p] & alive[c]
            if not live.any():
                break
            rivalled = np.zeros(idx.size, bool)
            rivalled[c[live]] = True
            alive[c[live & ~rivalled[p]]] = False
        placed[idx[alive]] = True
        settled.append((tree, todo, alive[done.size:]))
        todo = idx[~alive]
    return xs[placed], ys[placed], diam[placed]


def _rivals(tree, todo: np.ndarray, done: np.ndarray, settled, reach: float):
    """Every pair (p, c), p < c, of positions in ``concatenate([done,
    todo])`` within ``reach``, but for pairs of placed rocks, which never
    overlap: so an attempt searches around the rocks it moves, not again
    among all.
    ``settled`` holds each earlier attempt's tree of its candidates and
    which it placed (placed rocks keep their place)."""
    a, b = tree.query_pairs(reach, output_type="ndarray").T
    ps, cs = [a + done.size], [b + done.size]
    for earlier, rocks, kept in settled:
        near = tree.sparse_distance_matrix(earlier, reach, output_type="ndarray")
        near = near[kept[near["j"]]]
        ps.append(np.searchsorted(done, rocks[near["j"]]))
        cs.append(near["i"] + done.size)
    return np.concatenate(ps), np.concatenate(cs)


def _rocks(rng, z: np.ndarray, cell: float, x0: float, y0: float, L: float, step=None) -> Rocks:
    step = step or (lambda fraction: None)
    n = z.shape[0]
    diameters = _rock_diameters(rng, L * L)
    x, y, diam = _place_rocks(rng, diameters, x0, y0, L, lambda f: step(0.8 * f))
    step(0.8)
    height = diam * rng.uniform(*ROCK_H_PER_D, diam.size)
    u, v = (x - x0) / cell - 0.5, (y0 - y) / cell - 0.5
    resolved = diam >= 2.0 * cell
    # Unresolved rocks (< 2 cells, may miss every cell centre): deposit the
    # half-ellipsoid volume pi/6 D^2 h on the nearest cell as a mean height
    # over that cell (what an area-averaging sensor records), capped at h.
    s = ~resolved
    vol = math.pi / 6.0 * diam[s] ** 2 * height[s]
    dz = np.minimum(height[s], vol / cell**2).astype(np.float32)
    ii = np.clip(np.rint(v[s]).astype(np.intp), 0, n - 1)
    jj = np.clip(np.rint(u[s]).astype(np.intp), 0, n - 1)
    np.add.at(z, (ii, jj), dz)
    # Resolved rocks: half-ellipsoid cap h sqrt(1 - (r/a)^2) point-sampled at
    # cell centres, vectorised per window half-width. Footprints are
    # disjoint, so no cell gets two caps and plain fancy += is exact.
    half = np.ceil(diam / (2.0 * cell)).astype(np.intp)
    step(0.9)
    for w in np.unique(half[resolved]):
        m = np.flatnonzero(resolved & (half == w))
        off = np.arange(-w, w + 1)
        ii = np.rint(v[m]).astype(np.intp)[:, None, None] + off[None, :, None]
        jj = np.rint(u[m]).astype(np.intp)[:, None, None] + off[None, None, :]
        a = diam[m, None, None] / 2.0
        r2 = ((ii - v[m, None, None]) ** 2 + (jj - u[m, None, None]) ** 2) * cell**2
        cap = height[m, None, None] * np.sqrt(np.maximum(1.0 - r2 / a**2, 0.0))
        ii, jj = np.broadcast_arrays(ii, jj)
        keep = (cap > 0) & (ii >= 0) & (ii < n) & (jj >= 0) & (jj < n)
        z[ii[keep], jj[keep]] += cap[keep].astype(np.float32)
    return Rocks(*(_frozen(c) for c in (x, y, diam, height)))


def generate(
    seed: int = 0, size_m: float = 100.0, cell_size: float = 0.1, progress=None
) -> tuple[np.ndarray, SyntheticFeatures]:
    """Generate a deterministic Mars-like DEM and its feature ground truth.

    Parameters
    ----------
    seed : int
        Non-negative seed of ``np.random.default_rng``; same arguments give
        bit-identical output.
    size_m : float
        Edge length of the square patch in metres.
    cell_size : float
        Cell edge in metres; the grid has ``n = round(size_m / cell_size)``
        cells a side (2 <= n <= 16384).
    progress : callable, optional
        ``progress(fraction)`` between steps of at most a fraction of a
        second at 8192² (a job's cancel lands there, by an exception raised
        from it); the output does not depend on it.

    Returns
    -------
    z : numpy.ndarray
        float32, C-contiguous, shape ``(n, n)``; heights (m) at cell centres,
        row 0 north, column 0 west, origin ``(x_west, y_north) = (0, size_m)``.
    features : SyntheticFeatures
        The craters and rocks stamped into ``z`` (world metres).

    Raises
    ------
    InputError
        With ``field`` set to ``"seed"``, ``"size_m"`` or ``"cell_size"``.

    Example
    -------
    >>> z, feats = generate(seed=1, size_m=20.0, cell_size=0.1)
    >>> z.shape, z.dtype.name
    ((200, 200), 'float32')
    >>> bool((feats.rocks.diameter >= 0.05).all())
    True
    """
    if isinstance(seed, bool) or not isinstance(seed, Integral) or seed < 0:
        raise InputError(f"must be an integer >= 0, got {seed!r}", field="seed")
    size = _check_positive(size_m, "size_m")
    cell = _check_positive(cell_size, "cell_size")
    ratio = size / cell
    if not (N_RANGE[0] - 0.5 <= ratio < N_RANGE[1] + 0.5):
        raise InputError(
            f"size_m / cell_size = {ratio:.6g} cells a side; must round to "
            f"{N_RANGE[0]}..{N_RANGE[1]}", field="cell_size")
    n = int(round(ratio))
    # Independent streams, so e.g. a different crater count does not
    # reshuffle the rocks.
    rng_fractal, rng_craters, rng_rocks = np.random.default_rng(int(seed)).spawn(3)
    report = progress or (lambda fraction: None)
    # Shares of the time at 8192²: the fractal 45 %, the craters 5 %, the rocks 50 %.
    z = fractal(rng_fractal, n, cell, lambda f: report(0.45 * f))
    # Features live on the grid's actual footprint (n * cell may differ from
    # size_m by < cell/2 when size_m is not a multiple of cell_size).
    L, x0, y0 = n * cell, 0.0, size
    craters = _craters(rng_craters, z, cell, x0, y0, L, lambda f: report(0.45 + 0.05 * f))
    rocks = _rocks(rng_rocks, z, cell, x0, y0, L, lambda f: report(0.5 + 0.5 * f))
    report(1.0)
    return np.ascontiguousarray(z), SyntheticFeatures(craters=craters, rocks=rocks)
