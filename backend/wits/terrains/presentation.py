"""Terrain records as the API shows them (docs/tiles.md "Terrain record"): their metadata, status,
preparation job and tiles, and a level of a terrain's height pyramid."""
from __future__ import annotations

import numpy as np

from ..errors import NotFoundError, WitsError
from ..storage import jobs as jobs_store
from ..terrain import Terrain
from ..terrain.prepare import read_meta
from ..terrain.published import local_prepared
from .schema import TerrainOut, TilesInfo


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


def shown_status(record, job) -> tuple[str, str | None]:
    """A record's status and error as users see them: ``failed`` once its preparation job has ended
    without preparing it (the record still says ``preparing``)."""
    if record.status == "preparing" and job is not None and job.state in ("failed", "cancelled"):
        return "failed", job.error or "the preparation was cancelled"
    return record.status, record.error


def tiles_info(record, data_dir) -> TilesInfo | None:
    """The ``tiles`` of a terrain record (docs/tiles.md), from its prepared ``meta.json``; None unless ready."""
    if record.status != "ready":
        return None
    meta = _meta(data_dir, record.version)
    if meta is None:
        return None
    base = f"/api/terrains/{record.id}/v/{record.version}"
    layers = meta.get("layers") or ["hillshade"]
    return TilesInfo(minzoom=meta["minzoom"], maxzoom=meta["maxzoom"], height_zoom=meta["height_zoom"],
                     layers=layers, formats={k: v for k, v in {"ortho": "jpg", "hillshade": "png"}.items()
                                             if k in layers},
                     tms=f"{base}/tilematrixset", image=base + "/{layer}/{z}/{x}/{y}.{format}",
                     heights=base + "/heights/{z}/{x}/{y}.f32")


_META: dict[tuple, dict] = {}  # meta.json by (data dir, version): a version's files never change once prepared


def _meta(data_dir, version: str) -> dict | None:
    key = (str(data_dir), version)
    if key not in _META:
        try:
            _META[key] = read_meta(local_prepared(data_dir, version))
        except WitsError:
            return None
    return _META[key]


def terrain_out(record, data_dir, job=None) -> TerrainOut:
    """The API form of a terrain record (docs/tiles.md "Terrain record"), with its preparation ``job``."""
    status, error = shown_status(record, job)
    return TerrainOut(id=record.id, name=record.name, kind=record.kind, params=_public(record.params),
                      info=record.info, created_at=record.created_at, status=status,
                      progress=record.progress, error=error, version=record.version,
                      tiles=tiles_info(record, data_dir), job_id=job.id if job is not None else None)


def terrains_out(db, records, data_dir) -> list[TerrainOut]:
    """Several records' API form, their preparation jobs read at once."""
    jobs = jobs_store.preparations(db, [r.id for r in records])
    return [terrain_out(r, data_dir, jobs.get(r.id)) for r in records]


def _public(params: dict) -> dict:
    """A record's params without the resolved server paths of its sources."""
    return {k: v for k, v in (params or {}).items() if k != "sources"}
