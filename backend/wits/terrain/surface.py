"""The shape of a terrain's surface at world points: its gradient, slope angle and normal, by central
differences one cell wide of the bilinear heights (docs/design.md §3.3)."""
from __future__ import annotations

import numpy as np


def gradient(terrain, x, y) -> tuple[np.ndarray, np.ndarray]:
    """``(dz/dx, dz/dy)`` by central differences one cell wide.

    Examples
    --------
    >>> from wits.terrain.grid import Terrain
    >>> t = Terrain.from_array(np.tile(np.arange(10.0) * 0.1, (10, 1)), cell_size=1.0)
    >>> [round(float(g), 3) for g in gradient(t, 5.0, 5.0)]
    [0.1, 0.0]
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    hx, hy = terrain.resolution
    gx = (terrain.height(x + hx, y) - terrain.height(x - hx, y)) / (2 * hx)
    gy = (terrain.height(x, y + hy) - terrain.height(x, y - hy)) / (2 * hy)
    return gx, gy


def slope(terrain, x, y) -> np.ndarray:
    """Slope angle in degrees at world points (NaN where undefined)."""
    gx, gy = gradient(terrain, x, y)
    return np.degrees(np.arctan(np.hypot(gx, gy)))


def normal(terrain, x, y) -> np.ndarray:
    """Unit upward surface normals, shape ``(..., 3)``."""
    gx, gy = gradient(terrain, x, y)
    n = np.stack([-gx, -gy, np.ones_like(gx)], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)
