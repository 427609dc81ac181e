from typing import Annotated

from fastapi import APIRouter, Depends, File, Form, Query, Request, Response, UploadFile
from starlette.concurrency import run_in_threadpool

from ...jobs.preparations import queue_preparation
from ...terrains.presentation import heights_level, terrains_out
from ...terrains.registration import create_synthetic_terrain, register_terrain
from ...terrains.schema import RegisterTerrainIn, SyntheticTerrainIn, TerrainOut
from ...terrains.uploads import record_upload
from ...validation import NO_NUL
from ...storage import plans as store
from ...storage.models import User
from ...terrain.sources import roots_from_env
from ..resource_headers import LOCATED, located, not_modified
from ..deps import AppSettings, DataDir, DbSession, Images, Notify, Planner, Runner, Viewer, require
from ..images import png

router = APIRouter(prefix="/api/terrains", tags=["terrains"])
Admin = Annotated[User, Depends(require("admin"))]


# A terrain's files never change, and its ETag names the record (its id and creation time), so a new
# terrain under a reused id is a new answer: the browser may keep what it has.
KEPT = "private, max-age=3600"


def _out(db, record, data_dir) -> TerrainOut:
    return terrains_out(db, [record], data_dir)[0]


def _prepare_later(db, record, user, notify) -> None:
    """The preparation job, stored with the record; the runner looks once both are committed."""
    queue_preparation(db, record, user.id)
    notify.job_queued()


def _record_tag(record, what) -> str:
    """The ETag of one answer about a terrain record (``what``: the level, the image size)."""
    return f'"{record.id}-{int(record.created_at.timestamp() * 1e6)}-{what}"'


@router.get("")
def list_terrains(db: DbSession, data_dir: DataDir, _user: Viewer) -> list[TerrainOut]:
    return terrains_out(db, store.list_terrains(db), data_dir)


@router.post("", status_code=201, responses=LOCATED)
async def upload_terrain(db: DbSession, data_dir: DataDir, user: Planner, notify: Notify, response: Response,
                         name: Annotated[str, Form(min_length=1, max_length=200, pattern=NO_NUL)],
                         dem: Annotated[UploadFile, File()],
                         ortho: Annotated[UploadFile, File()] = None) -> TerrainOut:  # a file or none; never null
    """A DEM (GeoTIFF/COG, PDS3 .IMG, ISIS3 .cub) and optionally an ortho, as multipart form data.

    The files are opened as terrain before anything is recorded; a file that does not open is
    refused (422) and not kept. The answer is ``status: "preparing"``: the tile files are prepared
    by a job (``job_id``): queued even when the uploader has as many jobs as allowed (the file is here
    already), and counted towards their limit for the jobs they start next. Poll ``GET
    /api/terrains/{id}`` until ``ready``.
    """
    record = await run_in_threadpool(record_upload, db, data_dir, name, dem.file, dem.filename,
                                     ortho.file if ortho else None, ortho.filename if ortho else None, user)
    _prepare_later(db, record, user, notify)
    located(response, f"/api/terrains/{record.id}")
    return _out(db, record, data_dir)


@router.post("/register", status_code=202)
def register(data: RegisterTerrainIn, db: DbSession, settings: AppSettings, user: Admin,
             notify: Notify) -> TerrainOut:
    """Register a DEM (and ortho) already on the server (under ``WITS_TERRAIN_ROOTS``) or in S3.

    Checked now (a bad or unreachable file is a 4xx naming ``dem`` or ``ortho``, with nothing kept);
    referenced in place, or copied into the data directory with ``"copy": true``. The answer is 202
    with ``status: "preparing"`` and the ``job_id`` preparing it (queued whatever the caller's job
    limit, as an upload's); poll ``GET /api/terrains/{id}`` for progress until ``ready``.
    """
    roots = roots_from_env({"WITS_TERRAIN_ROOTS": settings.terrain_roots or ""}, settings.data_dir)
    record = register_terrain(db, settings.data_dir, roots, name=data.name, dem=data.dem, ortho=data.ortho,
                              copy=data.copy_files, user=user)
    _prepare_later(db, record, user, notify)
    return _out(db, record, settings.data_dir)


@router.post("/synthetic", status_code=201, responses=LOCATED)
def create_synthetic(data: SyntheticTerrainIn, db: DbSession, data_dir: DataDir, user: Planner,
                     response: Response) -> TerrainOut:
    record = create_synthetic_terrain(db, data, user, data_dir)
    located(response, f"/api/terrains/{record.id}")
    return _out(db, record, data_dir)


@router.get("/{terrain_id:int}")  # int: /api/terrains/synthetic is not a terrain id
def get_terrain(terrain_id: int, db: DbSession, data_dir: DataDir, _user: Viewer) -> TerrainOut:
    return _out(db, store.get_terrain(db, terrain_id), data_dir)


@router.get("/{terrain_id}/heights", response_class=Response,
            responses={200: {"content": {"application/octet-stream": {}}}})
def heights(terrain_id: int, request: Request, db: DbSession, runner: Runner, _user: Viewer,
            level: Annotated[int | None, Query(ge=0, le=30, description="0 = full resolution; the answer's "
                                                 "X-Levels says how many there are (more: 404)")] = None) -> Response:
    """Little-endian float32 heights of one pyramid level (default: the coarsest), row 0 north; NaN = none."""
    record = store.get_terrain(db, terrain_id)
    etag = _record_tag(record, f"h{-1 if level is None else level}")
    cache = {"ETag": etag, "Cache-Control": KEPT}
    if not_modified(request, etag):
        return Response(status_code=304, headers=cache)
    z, where = heights_level(runner.terrain_of(record), level)
    headers = {"X-Shape": f"{z.shape[0]},{z.shape[1]}", "X-Levels": str(where["levels"]),
               "X-Cell-Size": "{},{}".format(*where["cell_size"]), "X-Origin": "{},{}".format(*where["origin"]),
               **cache}
    return Response(z.tobytes(), media_type="application/octet-stream", headers=headers)


@router.get("/{terrain_id}/image", response_class=Response, responses={200: {"content": {"image/png": {}}}})
def image(terrain_id: int, request: Request, db: DbSession, runner: Runner, images: Images, _user: Viewer,
          max_size: Annotated[int, Query(ge=16, le=4096)] = 2048) -> Response:
    """The overhead view as PNG: the ortho if the terrain has one, else synthesized from the DEM.

    Encoded once per terrain and size; the browser may keep it (a terrain's files never change,
    and the ETag names the record, so a new terrain under a reused id is a new image)."""
    record = store.get_terrain(db, terrain_id)
    etag = _record_tag(record, max_size)
    headers = {"ETag": etag, "Cache-Control": KEPT}
    if not_modified(request, etag):
        return Response(status_code=304, headers=headers)
    data = images.get(etag, lambda: png(
        runner.terrain_of(record).overhead_image(max_size=max_size)))
    return Response(data, media_type="image/png", headers=headers)
