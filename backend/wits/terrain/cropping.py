"""The part of a terrain around a box, as an in-memory terrain of its own (with its own derived maps).

The solvers of a long drive work leg by leg on crops, so that the moving-window maps they need are
made for the cells a leg crosses, not for a whole mission DEM.
"""
from __future__ import annotations

import numpy as np

CROPS_KEPT = 4  # per terrain: nearby boxes share a crop, and a drive moves on


def crop_around(terrain, x_min, y_min, x_max, y_max, align: int = 256):
    """The crop covering a box, edges rounded out to multiples of ``align`` cells (:meth:`wits.Terrain.crop_around`).

    Examples
    --------
    >>> from wits.terrain.grid import Terrain
    >>> t = Terrain.from_array(np.zeros((600, 600)), cell_size=1.0)
    >>> crop_around(t, 10, 580, 20, 590).shape, crop_around(t, 10, 10, 20, 20).shape  # row 0 is north
    ((256, 256), (88, 256))
    >>> crop_around(t, 0, 0, 600, 600) is t
    True
    """
    (ox, oy), (dx, dy), (rows, cols) = terrain.origin, terrain.resolution, terrain.shape
    c0 = max(int(np.floor((x_min - ox) / dx / align)) * align, 0)
    c1 = min(int(np.ceil((x_max - ox) / dx / align)) * align, cols)
    r0 = max(int(np.floor((oy - y_max) / dy / align)) * align, 0)
    r1 = min(int(np.ceil((oy - y_min) / dy / align)) * align, rows)
    if (r0, r1, c0, c1) == (0, rows, 0, cols):
        return terrain
    r1, c1 = max(r1, r0 + 1), max(c1, c0 + 1)
    crops = terrain._derived.setdefault("crops", {})
    key = (r0, r1, c0, c1)
    if key not in crops:
        if len(crops) >= CROPS_KEPT:
            crops.pop(next(iter(crops)))
        crops[key] = type(terrain)(z=np.ascontiguousarray(terrain.z[r0:r1, c0:c1]),
                                   origin=(ox + c0 * dx, oy - r0 * dy), resolution=terrain.resolution,
                                   crs=terrain.crs, metadata=terrain.metadata)
    return crops[key]
