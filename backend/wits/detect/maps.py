"""Per-cell hazard measures: step height, slope, roughness and height above the local plane.

The least-squares plane over each cell's window comes from box means (whose cost per
cell does not depend on the window) of ``1, u, v, u², uv, v², z, uz, vz, z²`` (u, v the
cell's easting and northing), with nodata cells given weight 0; a compiled loop solves
the 2 x 2 normal equations per cell. The terrain is read in tiles with a halo of half a
window, so a memory-mapped 8192² DEM is never held as float64 at once.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import uniform_filter, uniform_filter1d

from .kernels import solve_planes, window_range

# A fit needs a quarter of its window valid (a terrain corner has just over that)
# and cells that are not nearly on one line.
MIN_VALID_FRACTION = 0.25
MIN_SPREAD = 1e-3
TILE = 512  # cells a side of a tile (and its halo): its float64 temporaries stay in the tens of MB


@dataclass(frozen=True)
class Windows:
    """Window sizes in cells, ``(rows, cols)``, both odd."""

    plane: tuple[int, int]
    step: tuple[int, int]

    @property
    def halo(self) -> tuple[int, int]:
        return (max(self.plane[0], self.step[0]) // 2, max(self.plane[1], self.step[1]) // 2)


def block_measures(z: np.ndarray, resolution: tuple[float, float], windows: Windows) -> dict[str, np.ndarray]:
    """The four measures of every cell of ``z`` (cells beyond ``z`` count as nodata).

    Parameters
    ----------
    z : ndarray, shape (rows, cols)
        Heights, NaN for nodata.
    resolution : (float, float)
        Cell width and height in metres.
    windows : Windows
        Plane-fit and step window sizes in cells.

    Returns
    -------
    dict of float32 arrays shaped like ``z``, NaN on nodata and where the plane
    fit is ill-posed: ``step_m`` (max - min heights under the step window),
    ``slope_deg`` (of the fitted plane), ``roughness_m`` (RMS residual of the
    fit), ``rock_m`` (height above the fitted plane; > 0 above it).

    Examples
    --------
    A 10° plane with a 0.3 m pillar: the slope is the plane's, the pillar
    stands 0.3 m above the plane fitted around it (less its own pull on the fit).

    >>> import numpy as np
    >>> x = np.arange(41) * 0.1
    >>> z = np.tile(x * np.tan(np.radians(10)), (41, 1))
    >>> z[20, 20] += 0.3
    >>> m = block_measures(z, (0.1, 0.1), Windows(plane=(29, 29), step=(7, 7)))
    >>> round(float(m["slope_deg"][5, 5]), 3), round(float(m["rock_m"][20, 20]), 3)
    (10.0, 0.3)
    """
    valid = np.isfinite(z)
    zv = z[valid]
    ref = float(zv.mean()) if zv.size else 0.0  # heights about their mean keep z² sums well conditioned
    zf = np.where(valid, np.asarray(z, np.float64) - ref, 0.0)
    rows, cols = z.shape
    dx, dy = resolution
    u = ((np.arange(cols) - cols / 2) * dx)[None, :]
    v = ((np.arange(rows) - rows / 2) * dy)[:, None]
    size = windows.plane

    def mean(a):
        return uniform_filter(a, size=size, mode="constant")

    if valid.all():
        # Separable and rank 1: the moments of u and v are products of 1-D box means.
        def col_mean(a):  # along a row: a function of the column
            return uniform_filter1d(a, size[1], mode="constant")[None, :]

        def row_mean(a):
            return uniform_filter1d(a, size[0], mode="constant")[:, None]

        m_r, m_c = row_mean(np.ones(rows)), col_mean(np.ones(cols))
        count = m_r * m_c
        mu, mv = col_mean(u[0]) / m_c, row_mean(v[:, 0]) / m_r
        cuu = col_mean(u[0] ** 2) / m_c - mu * mu
        cvv = row_mean(v[:, 0] ** 2) / m_r - mv * mv
        cuv = np.zeros((1, 1))
    else:
        weight = valid.astype(np.float64)
        count = mean(weight)
        with np.errstate(invalid="ignore", divide="ignore"):
            mu, mv = mean(weight * u) / count, mean(weight * v) / count
            cuu = mean(weight * u * u) / count - mu * mu
            cvv = mean(weight * v * v) / count - mv * mv
            cuv = mean(weight * u * v) / count - mu * mv
    shape = z.shape
    full = [np.broadcast_to(a, shape) for a in (count, mu, mv, cuu, cvv, cuv)]
    spread = (size[0] ** 2 - 1) * (size[1] ** 2 - 1) / 144.0 * (dx * dy) ** 2  # det of a full window
    out = {name: np.empty(shape, np.float32) for name in ("step_m", "slope_deg", "roughness_m", "rock_m")}
    solve_planes(*full, mean(zf), mean(zf * u), mean(zf * v), mean(zf * zf), zf, u[0], v[:, 0], valid,
                 MIN_VALID_FRACTION - 1e-9, MIN_SPREAD * spread, out["slope_deg"], out["roughness_m"], out["rock_m"])
    window_range(np.asarray(z, np.float32), windows.step[0] // 2, windows.step[1] // 2, out["step_m"])
    return out


def spans(start: int, stop: int, halo: int, size: int = TILE) -> list[tuple[int, int]]:
    """``(begin, end)`` pieces of ``start:stop``, ``size`` long, or twice the halo when that is longer
    (so the halo never more than doubles the work).

    Examples
    --------
    >>> spans(0, 1000, halo=14), spans(0, 100, halo=30, size=16)
    ([(0, 512), (512, 1000)], [(0, 60), (60, 100)])
    """
    step = max(size, 2 * halo, 1)
    return [(s, min(s + step, stop)) for s in range(start, stop, step)]
