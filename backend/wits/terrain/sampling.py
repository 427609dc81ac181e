"""Compiled bilinear sampling of a height grid (GDAL convention, docs/design.md §3).

These kernels are the innermost loop of the pose solver, so they are plain
scalar numba functions that the solver kernels inline. Heights live at cell
centres; between the outer edge and the first centre the edge value is held;
outside the raster, or where a neighbour that carries weight is NaN, the
result is NaN — never a made-up number.
"""
from __future__ import annotations

import numba as nb
import numpy as np

NAN = np.nan


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _cell_coords(nrows, ncols, x0, y0, dx, dy, x, y):
    """Fractional (row, col) of a point, clamped to the cell-centre lattice.

    Returns ``(-1, 0, 0, 0, 0)`` when the point is outside the raster or NaN.
    """
    fj = (x - x0) * (1.0 / dx) - 0.5
    fi = (y0 - y) * (1.0 / dy) - 0.5
    # Written so that NaN compares False and falls through to "outside".
    if not (fj >= -0.5 and fj <= ncols - 0.5 and fi >= -0.5 and fi <= nrows - 0.5):
        return -1, 0, 0.0, 0.0, 0
    clamp = 0
    if fj < 0.0:
        fj = 0.0
        clamp = 1
    elif fj > ncols - 1:
        fj = ncols - 1.0
        clamp = 1
    if fi < 0.0:
        fi = 0.0
        clamp |= 2
    elif fi > nrows - 1:
        fi = nrows - 1.0
        clamp |= 2
    i0 = min(int(fi), max(nrows - 2, 0))
    j0 = min(int(fj), max(ncols - 2, 0))
    return i0, j0, fi - i0, fj - j0, clamp


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _blend(z, i0, j0, ti, tj):
    nrows, ncols = z.shape
    i1 = i0 + 1 if i0 + 1 < nrows else i0
    j1 = j0 + 1 if j0 + 1 < ncols else j0
    v = 0.0
    w = (1.0 - ti) * (1.0 - tj)
    if w > 0.0:
        v += w * z[i0, j0]
    w = (1.0 - ti) * tj
    if w > 0.0:
        v += w * z[i0, j1]
    w = ti * (1.0 - tj)
    if w > 0.0:
        v += w * z[i1, j0]
    w = ti * tj
    if w > 0.0:
        v += w * z[i1, j1]
    return v


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def bilinear(z, x0, y0, dx, dy, x, y):
    """Height at world point (x, y); NaN outside the raster or on nodata."""
    nrows, ncols = z.shape
    fj = (x - x0) * (1.0 / dx) - 0.5
    fi = (y0 - y) * (1.0 / dy) - 0.5
    # (Multiplying by 1/dx lets the compiler hoist the division out of loops.)
    # Fast path for the interior, where all four weights are used: a NaN
    # result there can only come from a nodata neighbour that carries weight
    # or sits on a zero weight, so only NaN falls back to the careful blend.
    if fj > 0.0 and fi > 0.0 and fj < ncols - 1 and fi < nrows - 1:
        j0 = int(fj)
        i0 = int(fi)
        tj = fj - j0
        ti = fi - i0
        a = z[i0, j0]
        b = z[i0, j0 + 1]
        c = z[i0 + 1, j0]
        d = z[i0 + 1, j0 + 1]
        top = a + tj * (b - a)
        bot = c + tj * (d - c)
        v = top + ti * (bot - top)
        if v == v:
            return v
    i0, j0, ti, tj, _ = _cell_coords(nrows, ncols, x0, y0, dx, dy, x, y)
    if i0 < 0:
        return NAN
    return _blend(z, i0, j0, ti, tj)


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def bilinear_grad(z, x0, y0, dx, dy, x, y):
    """Height and its x/y derivatives at (x, y) (derivative 0 where clamped)."""
    nrows, ncols = z.shape
    i0, j0, ti, tj, clamp = _cell_coords(nrows, ncols, x0, y0, dx, dy, x, y)
    if i0 < 0:
        return NAN, NAN, NAN
    h = _blend(z, i0, j0, ti, tj)
    i1 = i0 + 1 if i0 + 1 < nrows else i0
    j1 = j0 + 1 if j0 + 1 < ncols else j0
    gx = 0.0
    gy = 0.0
    if (clamp & 1) == 0 and j1 != j0:
        top = z[i0, j1] - z[i0, j0]
        bot = z[i1, j1] - z[i1, j0]
        gx = ((1.0 - ti) * top + ti * bot) / dx
    if (clamp & 2) == 0 and i1 != i0:
        left = z[i1, j0] - z[i0, j0]
        right = z[i1, j1] - z[i0, j1]
        # Rows grow southwards, so d/dy = -d/drow.
        gy = -((1.0 - tj) * left + tj * right) / dy
    return h, gx, gy


@nb.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def nearest(z, x0, y0, dx, dy, x, y):
    """Value of the cell containing (x, y); NaN outside the raster."""
    nrows, ncols = z.shape
    fj = (x - x0) * (1.0 / dx)
    fi = (y0 - y) * (1.0 / dy)
    if fj >= 0.0 and fi >= 0.0 and fj < ncols and fi < nrows:
        return z[int(fi), int(fj)]
    return NAN


def read_only(a: np.ndarray) -> np.ndarray:
    """A read-only view of ``a`` (no copy), the one kind of grid the compiled kernels are handed.

    numba compiles a kernel once per signature, and a read-only array (a memory-mapped DEM) is another
    signature than a writable one: without this, a registered terrain's first simulation on a fresh
    install waited 10-16 s for a compile the warm-up had not made (tests/test_kernel_signatures.py).

    Examples
    --------
    >>> a = np.zeros((2, 2), np.float32)
    >>> read_only(a).flags.writeable, a.flags.writeable
    (False, True)
    """
    view = a.view()
    view.flags.writeable = False
    return view


@nb.njit(cache=True, nogil=True, error_model="numpy")
def sample_many(z, x0, y0, dx, dy, xs, ys, out):
    for k in range(xs.size):
        out[k] = bilinear(z, x0, y0, dx, dy, xs[k], ys[k])
