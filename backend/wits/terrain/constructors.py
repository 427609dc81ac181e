"""Making a :class:`~wits.terrain.grid.Terrain`: from an array, from a DEM file, or synthetic.

Each takes the class to make, so that :class:`Terrain`'s class methods stay its public face and this
module imports no grid.
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError, TerrainError
from ..validation import finite_array, finite_float, positive_float

# Olympus Mons rises 22 km; beyond 1000 km a value is a sentinel, not a height.
MAX_HEIGHT = 1e6


def from_array(cls, z, cell_size, origin=None, *, nodata=None, crs=None, metadata=None):
    """A ``cls`` wrapping a 2-D array of heights (:meth:`wits.Terrain.from_array`)."""
    try:
        arr = np.array(z, dtype=np.float64, copy=True)
    except (TypeError, ValueError, OverflowError):
        raise InputError("heights must be a regular 2-D array of numbers", field="z") from None
    if arr.ndim != 2 or arr.shape[0] < 1 or arr.shape[1] < 1:
        raise InputError(f"heights must be a 2-D array, got shape {arr.shape}", field="z")
    if nodata is not None:
        arr[arr == finite_float(nodata, "nodata")] = np.nan
    arr[np.isinf(arr)] = np.nan
    if not np.isfinite(arr).any():
        raise TerrainError("the terrain has no valid cell (all nodata)", field="z")
    worst = float(np.nanmax(np.abs(arr)))
    if worst > MAX_HEIGHT:
        raise InputError(f"a height of {worst:g} m is not a height (an undeclared nodata value? pass nodata=)",
                         field="z")
    dx, dy = resolution_of(cell_size)
    if origin is None:
        origin = (0.0, arr.shape[0] * dy)
    ox, oy = (float(v) for v in finite_array(origin, "origin", shape=(2,), bound=1e9))
    return cls(
        z=np.ascontiguousarray(arr, dtype=np.float32),
        origin=(ox, oy),
        resolution=(dx, dy),
        crs=crs,
        metadata=dict(metadata or {}),
    )


def from_file(cls, path, ortho=None, *, band=None, cache_dir=None, memory_map=None):
    """A ``cls`` of a DEM file, with an orthoimage checked now (:meth:`wits.Terrain.open`)."""
    from .io import open_dem

    dem = open_dem(path, band=band, cache_dir=cache_dir, memory_map=memory_map)
    terrain = cls(z=dem.z, origin=dem.origin, resolution=dem.resolution, crs=dem.crs, metadata=dem.metadata)
    terrain._derived["stats"] = dem.stats
    if ortho is not None:
        from .overhead import register_ortho

        # Refuse a bad orthoimage now, not when the view is first drawn.
        register_ortho(ortho, bounds=terrain.bounds, crs_wkt=terrain.crs, shape=(8, 8))
        terrain.metadata["ortho"] = str(ortho)
    return terrain


def synthetic(cls, seed=0, size_m=100.0, cell_size=0.1, progress=None):
    """A synthetic Mars-like ``cls`` with its craters and rocks as ``features`` (:meth:`wits.Terrain.synthetic`)."""
    from .synthetic import generate

    z, features = generate(seed=seed, size_m=size_m, cell_size=cell_size, progress=progress)
    n = z.shape[0]
    return cls(
        z=np.ascontiguousarray(z, dtype=np.float32),
        origin=(0.0, n * float(cell_size)),
        resolution=(float(cell_size), float(cell_size)),
        crs=None,
        metadata={"source": f"synthetic(seed={seed}, size_m={size_m}, cell_size={cell_size})"},
        features=features,
    )


def resolution_of(cell_size) -> tuple[float, float]:
    """``(dx, dy)`` of a cell size given as one number or a pair, each positive.

    Examples
    --------
    >>> resolution_of(0.5), resolution_of((1.0, 2.0))
    ((0.5, 0.5), (1.0, 2.0))
    """
    arr = np.atleast_1d(np.asarray(cell_size, dtype=np.float64))
    if arr.shape not in ((1,), (2,)):
        raise InputError("cell_size must be a number or a (dx, dy) pair", field="cell_size")
    dx = positive_float(arr[0], "cell_size")
    dy = positive_float(arr[-1], "cell_size")
    return dx, dy
