"""The content version of a terrain record (docs/tiles.md ``version``), a pure function of its row, and the
prepared files a version names."""
from __future__ import annotations

import functools
from pathlib import Path

from ..errors import NotFoundError, NotReadyError
from ..storage import plans as store
from ..terrain.prepare import content_version, read_meta
from ..terrain.published import local_prepared
from ..terrain.tiling import tile_matrix_set


def record_version(kind: str, params: dict, dem_file: str | None, ortho_file: str | None) -> str:
    """16 hex digits from what the terrain's files are.

    Synthetic: its generator parameters. Upload or copied file: the stored files' content-derived
    names. File referenced in place: the sources' fingerprints (path, size, mtime, etag).

    Examples
    --------
    >>> record_version("synthetic", {"seed": 1, "size_m": 100.0, "cell_size": 0.1}, None, None) == \\
    ...     record_version("synthetic", {"seed": 1, "size_m": 100.0, "cell_size": 0.1}, None, None)
    True
    """
    if kind == "synthetic":
        parts = {k: params.get(k) for k in ("seed", "size_m", "cell_size")}
    elif dem_file:
        parts = {"dem": dem_file, "ortho": ortho_file}
    else:
        sources = params.get("sources") or {}
        parts = {key: (sources.get(key) or {}).get("fingerprint") for key in ("dem", "ortho")}
    return content_version({"kind": "synthetic" if kind == "synthetic" else "files", **parts})


def ready(record):
    """``record`` if its files are prepared; otherwise :class:`wits.errors.NotReadyError` (409) saying why."""
    if record.status != "ready":
        why = f": {record.error}" if record.status == "failed" and record.error else ""
        raise NotReadyError(f"terrain {record.id} is {record.status}{why}", field="terrain_id")
    return record


def prepared_version(db, data_dir: Path, terrain_id: int, version: str):
    """``(meta, tms)`` of the terrain's prepared files at ``version``: its meta.json and TileMatrixSet.

    A version other than the record's current one is a 404 (checked before any path is made from it);
    a terrain still preparing or failed is a 409.
    """
    record = store.get_terrain(db, terrain_id)
    if version != record.version:
        raise NotFoundError(f"terrain {terrain_id} has no version {version[:40]!r}", field="version")
    ready(record)
    return _prepared(str(local_prepared(data_dir, version)))


@functools.lru_cache(maxsize=64)
def _prepared(folder: str):
    """meta.json and the TileMatrixSet of one prepared version (its files never change)."""
    meta = read_meta(folder)
    tms = tile_matrix_set(meta["bounds"], meta.get("crs"), meta["cell_size"], meta.get("ortho_res"))
    return meta, tms
