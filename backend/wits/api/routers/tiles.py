"""Tiles of a terrain in its own TileMatrixSet, and point queries of its height (docs/tiles.md).

Tile URLs carry the terrain's content version, so an answer never changes: it is
``immutable`` for a year and its ETag is the URL's own name. The reading is in
:mod:`wits.terrain.tiles`; this module only maps URLs and answers.
"""
from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path, Query, Request, Response

from ...errors import NotFoundError
from ...terrains import versions
from ...terrains.points import HeightOut, HeightsIn, HeightsOut, heights_at
from ...terrains.schema import TileMatrixSet
from ...storage import plans as store
from ...terrain import tiles
from ..deps import DataDir, DbSession, Runner, Viewer
from ..resource_headers import not_modified

router = APIRouter(prefix="/api/terrains", tags=["tiles"])

IMMUTABLE = "private, max-age=31536000, immutable"
# One pool per process: opening a COG per tile would cost more than reading the tile.
READERS = tiles.ReaderPool()
ENCODED = tiles.TileCache()
TileIndex = Annotated[int, Path(ge=-(2 ** 31), le=2 ** 31 - 1)]  # outside the matrix: 404, not a 500
NOT_READY = {409: {"description": "not_ready: the terrain's files are still being prepared (or failed)"}}
CACHED = {304: {"description": "not modified (If-None-Match named this ETag)"}, **NOT_READY}


def _cached(request: Request, etag: str, make, media_type: str, **headers) -> Response:
    cache = {"ETag": etag, "Cache-Control": IMMUTABLE}
    if not_modified(request, etag):
        return Response(status_code=304, headers=cache)
    return Response(ENCODED.get(etag, make), media_type=media_type, headers={**cache, **headers})


@router.get("/{terrain_id}/v/{version}/tilematrixset", response_model=TileMatrixSet, responses=CACHED)
def tilematrixset(terrain_id: int, version: str, request: Request, db: DbSession, data_dir: DataDir,
                  _user: Viewer) -> Response:
    """The terrain's OGC TileMatrixSet (JSON), in its own CRS."""
    _meta, tms = versions.prepared_version(db, data_dir, terrain_id, version)
    return _cached(request, f'"{version}-tms"', lambda: tms.model_dump_json(exclude_none=True).encode(),
                   "application/json")


@router.get("/{terrain_id}/v/{version}/heights/{z}/{x}/{y}.f32", response_class=Response,
            responses={200: {"content": {"application/octet-stream": {}}}, **CACHED})
def height_tile(terrain_id: int, version: str, z: TileIndex, x: TileIndex, y: TileIndex, request: Request,
                db: DbSession, data_dir: DataDir, _user: Viewer) -> Response:
    """Little-endian float32, 258 × 258: the tile's pixel centres plus a one-pixel border; NaN = none."""
    meta, tms = versions.prepared_version(db, data_dir, terrain_id, version)
    tiles.check_tile(tms, z, x, y)

    def make() -> bytes:
        with READERS.reader(meta["dem"], tms, key=version) as reader:
            return tiles.height_tile(reader, z, x, y).tobytes()

    return _cached(request, f'"{version}-h-{z}-{x}-{y}"', make, "application/octet-stream",
                   **{"X-Tile-Samples": str(tiles.HEIGHT_SAMPLES)})


@router.get("/{terrain_id}/v/{version}/{layer}/{z}/{x}/{y}.{format}", response_class=Response,
            responses={200: {"content": {"image/png": {}, "image/jpeg": {}, "image/webp": {}}}, **CACHED})
def image_tile(terrain_id: int, version: str, layer: str, z: TileIndex, x: TileIndex, y: TileIndex,
               format: str, request: Request, db: DbSession, data_dir: DataDir, _user: Viewer) -> Response:
    """An image tile, 256²: ``layer`` one of the terrain's ``tiles.layers``; ``format`` png, jpg or webp
    (PNG and WebP transparent where the layer has no data)."""
    meta, tms = versions.prepared_version(db, data_dir, terrain_id, version)
    if layer not in meta.get("layers", ()) or not meta.get(layer):
        raise NotFoundError(f"terrain {terrain_id} has no layer {layer[:40]!r}", field="layer")
    if format not in tiles.FORMATS:
        raise NotFoundError(f"format must be one of {', '.join(tiles.FORMATS)}", field="format")
    tiles.check_tile(tms, z, x, y)

    def make() -> bytes:
        with READERS.reader(meta[layer], tms, key=version) as reader:
            return tiles.image_tile(reader, z, x, y, format)

    return _cached(request, f'"{version}-{layer}-{z}-{x}-{y}.{format}"', make, tiles.FORMATS[format][1])


@router.get("/{terrain_id}/height", responses=NOT_READY)
def height(terrain_id: int, db: DbSession, runner: Runner, _user: Viewer,
           x: Annotated[float, Query(allow_inf_nan=False)], y: Annotated[float, Query(allow_inf_nan=False)]
           ) -> HeightOut:
    """The full-resolution bilinear height at (x, y) (docs/design.md §3.3); ``z`` null off the terrain or on nodata."""
    terrain = runner.terrain_of(versions.ready(store.get_terrain(db, terrain_id)))
    return HeightOut(x=x, y=y, z=heights_at(terrain, [x], [y])[0])


@router.post("/{terrain_id}/height", responses=NOT_READY)
def heights(terrain_id: int, data: HeightsIn, db: DbSession, runner: Runner, _user: Viewer) -> HeightsOut:
    """Full-resolution bilinear heights of up to 100,000 points, in order."""
    terrain = runner.terrain_of(versions.ready(store.get_terrain(db, terrain_id)))
    return HeightsOut(z=heights_at(terrain, data.x, data.y))
