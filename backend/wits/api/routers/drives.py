"""A plan's executed drives (docs/telemetry.md, "REST"): telemetry in as a file, listed, read as JSON or
Arrow, deleted. ``POST`` takes the file either as the multipart field ``file`` (the other fields as form
fields) or as the raw body, its format told by ``Content-Type`` (the other fields as query parameters).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from fastapi import APIRouter, Depends, Request, Response
from starlette.datastructures import UploadFile
from starlette.exceptions import HTTPException

from ...drives import service
from ...drives.comparison import comparison_arrow, drive_comparison
from ...drives.continuing import continue_from
from ...drives.schema import ContinueIn, Drive, DriveComparison, DriveDeleted, DriveDetail
from ...plans.presentation import plan_out
from ...plans.schema import Plan
from ...errors import InputError
from ...plans.columnar import MEDIA_TYPE as ARROW
from ...telemetry import MAX_BYTES
from ..deps import CurrentUser, DbSession, Notify, PlanDep, Planner, Runner, ScientistPlan
from ..encoded import wants_arrow
from ..resource_headers import LOCATED, located

router = APIRouter(prefix="/api/plans/{plan_id}/drives", tags=["drives"])

_FIELDS = {name: {"type": "string"} for name in service.FIELDS}
_FIELDS["sol"] = {"type": "integer", "minimum": 0}
_BODY = {"requestBody": {"required": True, "description": (
    "the telemetry file: multipart field 'file' with the other fields as form fields, or the raw body "
    "(text/csv, application/x-ndjson, application/octet-stream for a ROS 2 bag's .db3 or .mcap) with the "
    f"other fields as query parameters; at most {MAX_BYTES:,} bytes (docs/telemetry.md)"), "content": {
        "multipart/form-data": {"schema": {"type": "object", "required": ["file"], "properties": {
            "file": {"type": "string", "format": "binary"}, **_FIELDS}}},
        "text/csv": {"schema": {"type": "string"}},
        "application/x-ndjson": {"schema": {"type": "string"}},
        "application/octet-stream": {"schema": {"type": "string", "format": "binary"}}}},
    "parameters": [{"name": name, "in": "query", "required": False, "schema": schema}
                   for name, schema in _FIELDS.items()]}
_DETAIL = {200: {"content": {ARROW: {"schema": {"type": "string", "format": "binary", "description": (
    "the same drive with its columns as an Apache Arrow IPC stream: one record batch, the rest of the JSON "
    "document in the schema metadata 'wits:document' (docs/telemetry.md)")}}}}}


@dataclass
class Upload:
    data: bytes
    filename: str | None
    media_type: str | None
    fields: dict[str, str]


def _too_large() -> HTTPException:
    return HTTPException(413, f"the telemetry is over the limit of {MAX_BYTES:,} bytes")


async def _upload(request: Request) -> Upload:
    """The file and the fields of an import, read within :data:`~wits.telemetry.MAX_BYTES` (the body limit
    of api/limits.py holds the same cap while the body arrives)."""
    declared = request.headers.get("content-length", "")
    if declared.isdigit() and int(declared) > MAX_BYTES + 64 * 1024:  # room for a multipart's fields
        raise _too_large()
    media = request.headers.get("content-type", "")
    if media.lower().startswith("multipart/form-data"):
        if request.query_params:  # one place for the fields, so none is silently dropped
            raise InputError("with a multipart body the fields are form fields, not query parameters",
                             field=next(iter(request.query_params)))
        form = await request.form(max_files=1, max_fields=len(service.FIELDS))
        files = [v for k, v in form.multi_items() if isinstance(v, UploadFile)]
        if len(files) != 1 or form.get("file") is not files[0]:
            raise InputError("send the telemetry as one multipart field named 'file'", field="file")
        data = await files[0].read(MAX_BYTES + 1)
        if len(data) > MAX_BYTES:
            raise _too_large()
        fields = [(k, v) for k, v in form.multi_items() if k != "file"]
        filename, file_media = files[0].filename, files[0].content_type
    else:
        chunks, seen = [], 0
        async for chunk in request.stream():
            seen += len(chunk)
            if seen > MAX_BYTES:
                raise _too_large()
            chunks.append(chunk)
        data, fields, filename, file_media = b"".join(chunks), list(request.query_params.multi_items()), None, media
    names = [k for k, _ in fields]
    twice = next((k for k in names if names.count(k) > 1), None)
    if twice:
        raise InputError("is given twice", field=twice)
    if not data:
        raise InputError("the telemetry file is empty", field="file")
    return Upload(data, filename, file_media, dict(fields))


@router.post("", status_code=201, openapi_extra=_BODY, responses=LOCATED)
def import_drive(plan: ScientistPlan, upload: Annotated[Upload, Depends(_upload)], db: DbSession, user: CurrentUser,
                 notify: Notify, response: Response) -> Drive:
    """Scientist: store a drive's telemetry (CSV, JSON lines or a ROS 2 bag) as an executed drive of the
    plan, told to everyone on it; a plan ``sent`` becomes ``executed``. Bad rows: 422 naming the line."""
    fields = service.import_fields(upload.fields)
    record, events = service.import_drive(db, plan, upload.data, upload.filename, upload.media_type, fields, user)
    for event in events:
        notify.after_commit(event)
    located(response, f"/api/plans/{plan.id}/drives/{record.id}")
    return service.drive_out(record)


@router.get("")
def list_drives(plan: PlanDep, db: DbSession) -> list[Drive]:
    """The plan's executed drives, oldest first, without their columns."""
    return service.list_drives(db, plan)


@router.get("/{drive_id:int}", response_model=DriveDetail, responses=_DETAIL)
def get_drive(plan: PlanDep, drive_id: int, db: DbSession, request: Request) -> Response:
    """A drive with its columns: JSON, or an Arrow IPC stream with ``Accept: application/vnd.apache.arrow.stream``."""
    headers = {"Vary": "Accept, Accept-Encoding"}
    if wants_arrow(request):
        return Response(service.detail_arrow(db, plan, drive_id), media_type=ARROW, headers=headers)
    return Response(service.detail_json(db, plan, drive_id), media_type="application/json", headers=headers)


@router.delete("/{drive_id:int}")
def delete_drive(plan: ScientistPlan, drive_id: int, db: DbSession, user: CurrentUser, notify: Notify) -> DriveDeleted:
    """Scientist: delete a drive (a wrong file, say); the plan's status stays."""
    notify.after_commit(service.delete_drive(db, plan, drive_id, user))
    return DriveDeleted(deleted=drive_id)


@router.get("/{drive_id:int}/comparison", response_model=DriveComparison, responses=_DETAIL)
def compare_drive(plan: PlanDep, drive_id: int, db: DbSession, runner: Runner, request: Request) -> Response:
    """Predicted against executed: the residuals of a drive against the plan at the revision it executed
    (along- and cross-track, heading, pitch, roll, rocker, bogie), their RMS and maximum, the final error;
    the columns as an Arrow IPC stream with ``Accept: application/vnd.apache.arrow.stream``."""
    headers = {"Vary": "Accept, Accept-Encoding"}
    if wants_arrow(request):
        return Response(comparison_arrow(db, runner, plan, drive_id), media_type=ARROW, headers=headers)
    return Response(drive_comparison(db, runner, plan, drive_id).model_dump_json(), media_type="application/json",
                    headers=headers)


@router.post("/{drive_id:int}/continue", status_code=201, responses=LOCATED)
def continue_plan(plan: PlanDep, drive_id: int, data: ContinueIn, db: DbSession, user: Planner,
                  response: Response) -> Plan:
    """Planner: "Continue from here" — a new plan starting at the drive's executed end pose (its first
    waypoint the end position, its start heading the end heading), with the plan's rover, settings and
    hazards."""
    new = plan_out(continue_from(db, plan, drive_id, data, user))
    located(response, f"/api/plans/{new.id}")
    return new
