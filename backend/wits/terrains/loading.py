"""Terrain objects behind terrain records: synthetic ones regenerated, files opened; kept in an LRU."""
from __future__ import annotations

import threading
from collections import OrderedDict
from pathlib import Path

import numpy as np

from ..errors import NotFoundError, WitsError
from ..terrain import Terrain
from ..terrain.published import local_prepared, stored_file


class TerrainCache:
    """Loads the :class:`Terrain` of a record once and keeps the last few."""

    def __init__(self, data_dir: Path, size: int = 4):
        self.data_dir = Path(data_dir)
        self.size = size
        self._items: OrderedDict[tuple, Terrain] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, record) -> Terrain:
        # Keyed by status too: a terrain loaded while preparing is loaded again once its pyramid is on disk.
        key = (record.id, getattr(record, "status", "ready") == "ready")
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                return self._items[key]
        terrain = load(record, self.data_dir)
        with self._lock:
            self._items[key] = terrain
            self._items.pop((record.id, not key[1]), None)
            while len(self._items) > self.size:
                self._items.popitem(last=False)
        return terrain


def _source(record, data_dir: Path, key: str) -> str | None:
    """GDAL path of a record's DEM (``key="dem"``) or ortho: a stored file, else the registered source."""
    stored = record.dem_file if key == "dem" else record.ortho_file
    if stored:
        return stored_file(data_dir, stored)  # in the tile store when another replica received it
    source = ((record.params or {}).get("sources") or {}).get(key)
    return source["gdal_path"] if source else None


def ortho_path(record, data_dir: Path) -> str | None:
    """Where a record's orthoimage is read from, or None."""
    return None if record.kind == "synthetic" else _source(record, data_dir, "ortho")


def load(record, data_dir: Path) -> Terrain:
    """The terrain of a record; a ready one uses its persisted pyramid (memory-mapped, not rebuilt).

    Examples
    --------
    >>> terrain = load(store.get_terrain(db, 1), settings.data_dir)  # doctest: +SKIP
    """
    if record.kind == "synthetic":
        p = record.params
        terrain = Terrain.synthetic(seed=p["seed"], size_m=p["size_m"], cell_size=p["cell_size"])
    else:
        terrain = Terrain.open(_source(record, data_dir, "dem"), ortho=ortho_path(record, data_dir),
                               cache_dir=Path(data_dir) / "cache")
    version = getattr(record, "version", None)
    if version and getattr(record, "status", None) == "ready":
        try:
            folder = local_prepared(data_dir, version, pyramid=True) / "pyramid"
        except WitsError:  # the tile store cannot be read now: the pyramid is built instead
            folder = None
        if folder is not None and folder.is_dir():
            terrain.pyramid().load(folder)
    return terrain


def describe(terrain: Terrain) -> dict:
    """The JSON metadata kept with a terrain record."""
    info = terrain.info()
    return {k: info[k] for k in ("shape", "cell_size", "bounds", "z_range", "valid_fraction", "body", "crs")}


def heights_level(terrain: Terrain, level: int | None) -> tuple[np.ndarray, dict]:
    """One level of the terrain's height pyramid (None or -1: the coarsest) and where it lies.

    Returns the heights as C-contiguous little-endian float32 (row 0 north, NaN = none) and
    ``{"levels", "cell_size", "origin"}``; a level the pyramid does not have is a NotFoundError
    (``level``): how many levels a terrain has depends on its size, so no schema can bound it.

    Examples
    --------
    >>> z, where = heights_level(Terrain.synthetic(seed=1, size_m=20, cell_size=0.1), 0)
    >>> z.shape, z.dtype.str, where["cell_size"]
    ((200, 200), '<f4', (0.1, 0.1))
    """
    pyramid = terrain.pyramid()
    k = pyramid.n_levels - 1 if level is None or level == -1 else level
    if not 0 <= k < pyramid.n_levels:
        raise NotFoundError(f"no level {level}: this terrain's pyramid has levels 0 to {pyramid.n_levels - 1}",
                            field="level")
    scale = pyramid.cell_scale(k)
    return np.ascontiguousarray(pyramid.level(k), dtype="<f4"), {
        "levels": pyramid.n_levels, "cell_size": (terrain.resolution[0] * scale, terrain.resolution[1] * scale),
        "origin": tuple(terrain.origin)}
