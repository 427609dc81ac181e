"""Storing, listing, reading and deleting a plan's executed drives. Routes (and the simulated drive's
job) call these; the caller commits. A drive is parsed and checked whole before anything is written,
so a bad file stores nothing; a stored one is logged as a ``drive_added`` event at the plan's revision
(it is no edit: the revision stays, an approval holds), which the plan's event socket tells everyone.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import PurePath

import numpy as np
from pydantic_core import to_json

from .. import telemetry
from ..errors import InputError
from ..plans import status
from ..plans.columnar import columns_to_arrow
from ..storage import drives as store
from ..storage import plans as plan_store
from ..telemetry.ipc import from_ipc, to_ipc
from .schema import Drive, DrivePose

FIELDS = ("name", "sol", "source", "format", "odometry_topic", "joint_topic", "joint_map")
MAX_TEXT = {"name": 200, "source": 64, "format": 16, "odometry_topic": 256, "joint_topic": 256, "joint_map": 8192}


@dataclass(frozen=True)
class ImportFields:
    """What an import says besides its file (docs/telemetry.md, "REST"): all optional."""

    name: str | None = None
    sol: int | None = None
    source: str = ""
    format: str | None = None
    odometry_topic: str | None = None
    joint_topic: str | None = None
    joint_map: str | None = None


def import_fields(raw: Mapping[str, str]) -> ImportFields:
    """The fields of an import from form fields or query parameters (text), each checked by name.

    Examples
    --------
    >>> import_fields({"name": "sol 12 drive", "sol": "12"})
    ImportFields(name='sol 12 drive', sol=12, source='', format=None, odometry_topic=None, joint_topic=None, joint_map=None)
    >>> import_fields({"sol": "twelve"})
    Traceback (most recent call last):
    ...
    wits.errors.InputError: sol: must be a whole number of sols (>= 0), got 'twelve'
    """
    values: dict = {}
    for key, value in raw.items():
        if key not in FIELDS:
            raise InputError(f"unknown field {key!r}; the fields are file, {', '.join(FIELDS)}", field=key)
        if not isinstance(value, str):
            raise InputError("must be text", field=key)
        if len(value) > MAX_TEXT.get(key, 16):
            raise InputError(f"is longer than {MAX_TEXT.get(key, 16)} characters", field=key)
        if "\x00" in value:
            raise InputError("must not contain NUL characters", field=key)
        values[key] = value.strip()
    if "sol" in values:
        text = values.pop("sol")
        if text:
            if not text.isdigit() or int(text) >= 2**31:
                raise InputError(f"must be a whole number of sols (>= 0), got {text!r}", field="sol")
            values["sol"] = int(text)
    for key in ("name", "format", "odometry_topic", "joint_map"):
        if key in values and not values[key]:
            values.pop(key)  # empty: the default (joint_topic "" means: no joint states)
    return ImportFields(**values)


def _pose(tel, i: int) -> dict:
    return {"t_s": float(tel["t_s"][i]), "x": float(tel["x"][i]), "y": float(tel["y"][i]),
            "heading_deg": float(tel["heading_deg"][i])}


def drive_out(record) -> Drive:
    """A stored drive as the API lists it."""
    s = record.summary
    return Drive(id=record.id, plan_id=record.plan_id, plan_revision=record.plan_revision, name=record.name,
                 sol=record.sol, source=record.source, format=record.format, samples=record.samples,
                 duration_s=record.duration_s, distance_m=record.distance_m, start=DrivePose(**s["start"]),
                 end=DrivePose(**s["end"]), column_names=s["columns"], created_by=record.created_by,
                 created_at=record.created_at)


def store_drive(db, plan, tel: telemetry.Telemetry, *, name: str, author: str, sol: int | None = None,
                source: str = "", fmt: str = "columns", revision: int | None = None):
    """Store ``tel`` as an executed drive of ``plan``; returns ``(record, events)`` (hand each event to
    ``notify.after_commit``).

    ``revision``: the plan revision it executed (default: the revision sent, else the current one).
    When it is the revision sent, the plan is marked executed (plans/status.py ``mark_executed``).
    """
    if revision is None:
        revision = plan.sent_revision if plan.sent_revision is not None else plan.revision
    record = store.add_drive(db, plan_id=plan.id, plan_revision=revision, name=name, sol=sol, source=source,
                             format=fmt, samples=len(tel), duration_s=tel.duration_s, distance_m=tel.distance_m,
                             summary={"start": _pose(tel, 0), "end": _pose(tel, -1), "columns": tel.present()},
                             columns=to_ipc(tel), created_by=author)
    events = [plan_store.log_event(db, plan, store.DRIVE_ADDED, {"drive": drive_out(record).model_dump(mode="json")},
                                   author)]
    if plan.sent_revision is not None and revision == plan.sent_revision:
        executed = status.mark_executed(db, plan.id, revision, author)
        if executed is not None:
            events.append(executed)
    return record, events


def import_drive(db, plan, data: bytes, filename: str | None, media_type: str | None, fields: ImportFields, user):
    """Read a telemetry file (CSV, JSON lines or a ROS 2 bag; ``fields.format``, else told by the file's
    name or media type) and store it as a drive of ``plan``; returns ``(record, events)``."""
    fmt = fields.format or telemetry.format_of(filename, media_type)
    tel = telemetry.read(data, fmt, odometry_topic=fields.odometry_topic, joint_topic=fields.joint_topic,
                         joint_map=fields.joint_map)
    stem = PurePath(filename).stem[:200] if filename else ""
    name = fields.name or stem or (f"sol {fields.sol} drive" if fields.sol is not None else "drive")
    return store_drive(db, plan, tel, name=name, author=user.username, sol=fields.sol, source=fields.source, fmt=fmt)


def list_drives(db, plan) -> list[Drive]:
    return [drive_out(r) for r in store.list_drives(db, plan.id)]


def telemetry_of(db, plan, drive_id: int) -> tuple[Drive, telemetry.Telemetry]:
    """A drive and its telemetry."""
    record = store.get_drive(db, plan.id, drive_id, with_columns=True)
    return drive_out(record), from_ipc(record.columns)


def _nullable(a: np.ndarray) -> list:
    return [None if v != v else v for v in a.tolist()]  # v != v: NaN


def detail_json(db, plan, drive_id: int) -> bytes:
    """The :class:`~wits.drives.schema.DriveDetail` JSON of a drive: the columns it has, NaN as null."""
    drive, tel = telemetry_of(db, plan, drive_id)
    columns = {name: _nullable(a) for name, a in tel.columns(only_present=True).items()}
    return to_json({**drive.model_dump(mode="json"), "columns": columns})


def detail_arrow(db, plan, drive_id: int) -> bytes:
    """The same as an Arrow IPC stream (plans/columnar.py): the columns one record batch, the rest of
    the document in the schema metadata ``wits:document`` with ``columns`` null."""
    drive, tel = telemetry_of(db, plan, drive_id)
    document = {**drive.model_dump(mode="json"), "columns": None}
    return columns_to_arrow(tel.columns(only_present=True), document, ("columns",))


def delete_drive(db, plan, drive_id: int, user):
    """Delete a drive of ``plan``; returns the ``drive_deleted`` event. The plan's status stays."""
    record = store.get_drive(db, plan.id, drive_id)
    store.delete_drive(db, record)
    return plan_store.log_event(db, plan, store.DRIVE_DELETED, {"drive_id": drive_id, "name": record.name},
                                user.username)
