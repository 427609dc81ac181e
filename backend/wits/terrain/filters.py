"""Moving-window maps of a terrain's heights, cached with it: the highest height around each cell and
the local relief. The pose solver reads belly clearance and wheel steps from them."""
from __future__ import annotations

import numpy as np


def local_max(terrain, window: int) -> np.ndarray:
    """Highest height within a ``window`` x ``window`` cell square around each cell (:meth:`wits.Terrain.local_max`).

    Examples
    --------
    >>> from wits.terrain.grid import Terrain
    >>> local_max(Terrain.from_array([[0.0, 1.0, 0.0]], cell_size=1.0), 3).tolist()
    [[1.0, 1.0, 1.0]]
    """
    return filtered(terrain, "max", window)


def local_relief(terrain, window: int, scale: float = 1.0) -> np.ndarray:
    """``scale * max(local_max - z, z - local_min)``, NaN on nodata (:meth:`wits.Terrain.local_relief`)."""
    key = ("relief", max(int(window), 1), float(scale))
    if key not in terrain._derived:
        relief = filtered(terrain, "max", window) - terrain.z
        np.maximum(relief, terrain.z - filtered(terrain, "min", window), out=relief)
        if scale != 1.0:
            relief *= np.float32(scale)
        terrain._derived[key] = relief
    return terrain._derived[key]


def filtered(terrain, kind: str, window: int) -> np.ndarray:
    """The ``"max"`` or ``"min"`` filter of the heights over a square window; nodata never wins, and a
    square of only nodata stays NaN. Cached per kind and window."""
    window = max(int(window), 1)
    key = (kind, window)
    if key not in terrain._derived:
        from scipy.ndimage import maximum_filter, minimum_filter  # scipy: loaded by the first solver run

        fill = -np.inf if kind == "max" else np.inf
        filt = maximum_filter if kind == "max" else minimum_filter
        out = filt(np.where(np.isnan(terrain.z), fill, terrain.z), size=window, mode="nearest")
        out[np.isinf(out)] = np.nan
        terrain._derived[key] = np.ascontiguousarray(out, dtype=np.float32)
    return terrain._derived[key]
