"""A terrain's overhead view as one image: its orthoimage registered onto the DEM, or a hillshade in
Mars tones made from the heights (the coarsest pyramid level that is big enough)."""
from __future__ import annotations

import numpy as np


def overhead_image(terrain, max_size: int = 4096) -> np.ndarray:
    """RGBA uint8, row 0 north, covering the terrain's bounds, at most ``max_size`` pixels on the long
    side (:meth:`wits.Terrain.overhead_image`). Cached per size."""
    key = ("overhead", int(max_size))
    if key not in terrain._derived:
        from .overhead import register_ortho, synthesize_overhead  # rasterio, numba: on the first view

        rows, cols = terrain.shape
        ortho = terrain.metadata.get("ortho")
        if ortho:
            factor = min(terrain.cell_size / ortho_resolution(ortho), max_size / max(rows, cols))
            factor = max(factor, 1.0 / max(rows, cols))
            shape = (max(int(round(rows * factor)), 1), max(int(round(cols * factor)), 1))
            image = register_ortho(ortho, bounds=terrain.bounds, crs_wkt=terrain.crs, shape=shape)
        else:
            pyramid = terrain.pyramid()
            level = next((k for k in range(pyramid.n_levels) if max(pyramid.shape_of(k)) <= max_size),
                         pyramid.n_levels - 1)
            scale = pyramid.cell_scale(level)
            z = terrain.z if level == 0 else pyramid.level(level)
            image = synthesize_overhead(np.asarray(z), (terrain.resolution[0] * scale, terrain.resolution[1] * scale))
        terrain._derived[key] = image
    return terrain._derived[key]


def ortho_resolution(path) -> float:
    """The orthoimage's pixel size in its own units (the DEM's when the CRSs agree)."""
    from .untrusted import open_raster

    with open_raster(path, "ortho", field="ortho") as ds:
        return float(min(abs(ds.res[0]), abs(ds.res[1])))
