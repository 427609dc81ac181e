"""Terrain objects behind terrain records: synthetic ones regenerated, files opened; kept in an LRU."""
from __future__ import annotations

import threading
from collections import OrderedDict
from concurrent.futures import Future
from pathlib import Path

from ..errors import WitsError
from ..terrain import Terrain
from ..terrain.published import local_prepared, stored_file


class TerrainCache:
    """Loads the :class:`Terrain` of a record once and keeps the last few.

    Requests that ask for a terrain while it is being loaded wait for that load instead of each loading
    it again (eight clients opening one plan made eight copies of its terrain; tests/test_terrain_cache.py).
    A failed load fails its waiters too, and is not remembered: the next request tries again.
    """

    def __init__(self, data_dir: Path, size: int = 4):
        self.data_dir = Path(data_dir)
        self.size = size
        self._items: OrderedDict[tuple, Terrain] = OrderedDict()
        self._loading: dict[tuple, Future] = {}
        self._lock = threading.Lock()

    def get(self, record) -> Terrain:
        # Keyed by status too: a terrain loaded while preparing is loaded again once its pyramid is on disk.
        key = (record.id, getattr(record, "status", "ready") == "ready")
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                return self._items[key]
            pending = self._loading.get(key)
            loads = pending is None
            if loads:
                pending = self._loading[key] = Future()
        if not loads:
            return pending.result()  # as long as the load takes: what this request would have spent itself
        try:
            terrain = load(record, self.data_dir)
        except BaseException as e:
            with self._lock:
                del self._loading[key]
            pending.set_exception(e)
            raise
        with self._lock:
            del self._loading[key]
            self._items[key] = terrain
            self._items.pop((record.id, not key[1]), None)
            while len(self._items) > self.size:
                self._items.popitem(last=False)
        pending.set_result(terrain)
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
