from typing import Annotated, Literal

from fastapi import APIRouter, Depends, File, Form, Request, Response, UploadFile

from ...errors import InputError
from ...interchange import PlanDocument
from ...interchange.rows import MAX_FILE_BYTES
from ...plans import interchange, service
from ...plans.presentation import hazard_out, plan_out
from ...plans.schema import ImportResult, Plan
from ...storage import plans as store
from ..resource_headers import LOCATED, located
from ..deps import CurrentUser, DbSession, IfMatch, Notify, PlanDep, Planner, PlanTerrain, Runner, ScientistPlan, \
    based_on

router = APIRouter(tags=["interchange"])

ExportName = Literal["plan.json", "hazards.geojson", "hazards.csv", "waypoints.geojson", "waypoints.csv",
                     "poses.csv", "path.geojson", "path.kml"]
# plan.json is the one JSON file: its schema is the plan document's.
_FILES = {200: {"model": PlanDocument, "content": {media: {} for media in sorted(set(interchange.EXPORTS.values()))}}}
_PLAN_FILE = {"requestBody": {"required": True, "content": {"application/json": {"schema": {
    "type": "object", "description": "a plan file as exported (shared-schemas/PlanDocument.schema.json)"}}}}}


@router.get("/api/plans/{plan_id}/export/{name}", response_class=Response, responses=_FILES)
def export(plan: PlanDep, name: ExportName, db: DbSession, runner: Runner) -> Response:
    """The plan as a file: plan.json (round-trips through import), hazards and waypoints as GeoJSON or CSV
    (terrain CRS), the simulated poses as CSV, the classified path as GeoJSON or KML (longitude/latitude)."""
    simulation = runner.simulation(db, plan).data if name in interchange.NEEDS_SIMULATION else None
    content, media = interchange.export_file(name, plan, store.get_terrain(db, plan.terrain_id), simulation)
    return Response(content, media_type=media,
                    headers={"Content-Disposition": f'attachment; filename="plan-{plan.id}-{name}"'})


async def _raw_body(request: Request) -> bytes:
    return await request.body()


@router.post("/api/plans/import", status_code=201, openapi_extra=_PLAN_FILE, responses=LOCATED)
def import_plan(data: Annotated[bytes, Depends(_raw_body)], db: DbSession, user: Planner, runner: Runner,
                response: Response) -> Plan:
    """A new plan from a plan file (the body, as exported), on the terrain it names; bad rows: 422 ``bad_rows``."""
    plan = interchange.import_plan(db, data, lambda terrain_id: runner.terrain(db, terrain_id), user)
    located(response, f"/api/plans/{plan.id}")
    return plan_out(plan)


def _read(upload: UploadFile) -> bytes:
    data = upload.file.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise InputError(f"the file is over {MAX_FILE_BYTES // 2**20} MiB", field="file")
    return data


@router.post("/api/plans/{plan_id}/hazards/import")
def import_hazards(plan: ScientistPlan, terrain: PlanTerrain, file: Annotated[UploadFile, File()], db: DbSession,
                   user: CurrentUser, header: IfMatch, notify: Notify,
                   revision: Annotated[int, Form()] = None) -> ImportResult:  # int: a form field is never null
    """Add every hazard of a CSV or GeoJSON file (multipart field ``file``) in one revision, or none of them."""
    added, event = interchange.import_hazards(db, plan, terrain, _read(file), file.filename, file.content_type,
                                              based_on(header, revision), user)
    notify.after_commit(event)
    return ImportResult(revision=plan.revision, plan_id=plan.id, count=len(added),
                        hazards=[hazard_out(h) for h in added])


@router.put("/api/plans/{plan_id}/waypoints/import")
def import_waypoints(plan: ScientistPlan, terrain: PlanTerrain, file: Annotated[UploadFile, File()],
                     db: DbSession, user: CurrentUser, header: IfMatch, notify: Notify,
                     revision: Annotated[int, Form()] = None) -> ImportResult:
    """Replace the waypoints by those of a CSV or GeoJSON file (multipart field ``file``)."""
    count, event = interchange.import_waypoints(db, plan, terrain, _read(file), file.filename, file.content_type,
                                                based_on(header, revision), user)
    notify.after_commit(event)
    return ImportResult(revision=plan.revision, plan_id=plan.id, count=count, waypoints=plan.waypoints)
