"""Point queries of a terrain's height (docs/tiles.md): one point, or a batch of up to 100,000.

The answer is the full-resolution bilinear height of docs/design.md §3.3 (``Terrain.height``),
not a tile's sample: a hazard placed on a rock gets the rock's height.
"""
from __future__ import annotations

import math

import numpy as np
from pydantic import BaseModel, Field, ValidationInfo, field_validator

from ..traverse.settings import StrictIn as _In

MAX_POINTS = 100_000


class HeightOut(BaseModel):
    """``GET /api/terrains/{id}/height``: the point asked and its height (null off the terrain or on nodata)."""

    x: float
    y: float
    z: float | None


class HeightsIn(_In):
    """``POST /api/terrains/{id}/height``: world coordinates (metres, the terrain's CRS), equally many."""

    x: list[float] = Field(max_length=MAX_POINTS)
    y: list[float] = Field(max_length=MAX_POINTS)

    @field_validator("y")
    @classmethod
    def _paired(cls, y: list[float], info: ValidationInfo) -> list[float]:
        x = info.data.get("x")  # absent when x itself was refused
        if x is not None and len(x) != len(y):
            raise ValueError(f"y has {len(y)} values, x has {len(x)}; give one y per x")
        return y


class HeightsOut(BaseModel):
    """One height per point, in order; null off the terrain or on nodata."""

    z: list[float | None]


def heights_at(terrain, x, y) -> list[float | None]:
    """Bilinear heights at world points as a JSON-able list, None where there is none.

    Examples
    --------
    >>> from wits import Terrain
    >>> t = Terrain.from_array([[0.0, 1.0], [0.0, 1.0]], cell_size=1.0)
    >>> heights_at(t, [0.5, 1.0, 9.0], [1.0, 1.0, 1.0])
    [0.0, 0.5, None]
    """
    z = terrain.height(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
    return [v if math.isfinite(v) else None for v in z.tolist()]
