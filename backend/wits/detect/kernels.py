"""Compiled per-cell pieces of the hazard maps: the plane solve and the step window's range.

Written as loops because in numpy each is a few dozen whole-tile temporaries (the solve) or a
generic filter (the range), which together cost more than the box filters they follow.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

DEG = 180.0 / math.pi
JIT = dict(cache=True, nogil=True, error_model="numpy")

# One signature each, given: the means come as broadcast views or whole arrays, the heights as a tile
# of a memory-mapped DEM (read-only, strided) or a copy, and each mix was a compile of its own, made on a
# fresh install's first detection of such a terrain, not by the warm-up (tests/test_kernel_signatures.py).
IN_2D = nb.types.Array(nb.float64, 2, "A", readonly=True)
IN_1D = nb.types.Array(nb.float64, 1, "A", readonly=True)
MASK_2D = nb.types.Array(nb.boolean, 2, "A", readonly=True)
HEIGHTS_2D = nb.types.Array(nb.float32, 2, "A", readonly=True)
OUT_2D = nb.types.Array(nb.float32, 2, "A")
SOLVE_PLANES = nb.types.void(*[IN_2D] * 11, IN_1D, IN_1D, MASK_2D, nb.float64, nb.float64, OUT_2D, OUT_2D, OUT_2D)
WINDOW_RANGE = nb.types.void(HEIGHTS_2D, nb.int64, nb.int64, OUT_2D)


@nb.njit(SOLVE_PLANES, **JIT)
def solve_planes(count, mu, mv, cuu, cvv, cuv, mean_z, mean_uz, mean_vz, mean_zz, zf, u, v, valid,
                 min_count, min_det, slope, rough, rock):
    """Least-squares plane of each cell's window from its box means; writes slope (degrees), RMS
    residual and the cell's height above the plane, NaN where the fit is ill-posed.

    Window means of the weight (``count``), of u, v and their centred second moments come in as
    arrays that may be broadcast views (stride 0) when no cell is nodata.
    """
    rows, cols = zf.shape
    for i in range(rows):
        for j in range(cols):
            n = count[i, j]
            det = cuu[i, j] * cvv[i, j] - cuv[i, j] * cuv[i, j]
            if not valid[i, j] or n < min_count or not det > min_det:  # a NaN det is ill-posed too
                slope[i, j] = np.nan
                rough[i, j] = np.nan
                rock[i, j] = np.nan
                continue
            mz = mean_z[i, j] / n
            cuz = mean_uz[i, j] / n - mu[i, j] * mz
            cvz = mean_vz[i, j] / n - mv[i, j] * mz
            czz = mean_zz[i, j] / n - mz * mz
            a = (cvv[i, j] * cuz - cuv[i, j] * cvz) / det
            b = (cuu[i, j] * cvz - cuv[i, j] * cuz) / det
            slope[i, j] = math.atan(math.hypot(a, b)) * DEG
            rough[i, j] = math.sqrt(max(czz - a * cuz - b * cvz, 0.0))
            rock[i, j] = zf[i, j] - (mz + a * (u[j] - mu[i, j]) + b * (v[i] - mv[i, j]))


@nb.njit(WINDOW_RANGE, **JIT)
def window_range(z, half_r, half_c, out):
    """Highest minus lowest non-NaN height within ``±half_r`` rows and ``±half_c`` columns (the
    window cut at the edges), NaN on NaN cells. Separable: rows, then columns."""
    rows, cols = z.shape
    hi = np.empty((rows, cols), np.float32)
    lo = np.empty((rows, cols), np.float32)
    for i in range(rows):
        for j in range(cols):
            high, low = -np.inf, np.inf
            for k in range(max(j - half_c, 0), min(j + half_c + 1, cols)):
                h = z[i, k]
                if h == h:
                    high = max(high, h)
                    low = min(low, h)
            hi[i, j] = high
            lo[i, j] = low
    top = np.empty(cols, np.float32)
    bottom = np.empty(cols, np.float32)
    for i in range(rows):  # row by row, so the inner loops run along memory
        top[:] = -np.inf
        bottom[:] = np.inf
        for k in range(max(i - half_r, 0), min(i + half_r + 1, rows)):
            for j in range(cols):
                top[j] = max(top[j], hi[k, j])
                bottom[j] = min(bottom[j], lo[k, j])
        for j in range(cols):
            out[i, j] = top[j] - bottom[j] if z[i, j] == z[i, j] else np.nan
