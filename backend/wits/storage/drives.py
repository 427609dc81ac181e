"""A plan's executed drives (docs/telemetry.md): stored whole in one INSERT, listed without their
columns (deferred: a list reads no telemetry), read one at a time with them."""
from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.orm import Session, undefer

from ..errors import NotFoundError
from .models import DriveRecord, PlanRecord
from .values import storable

# The plan events of drives: logged at the plan's revision, they make none (storage/plans.py event_at).
DRIVE_ADDED, DRIVE_DELETED = "drive_added", "drive_deleted"


def add_drive(db: Session, **fields) -> DriveRecord:
    record = DriveRecord(**fields)
    db.add(record)
    db.flush()
    return record


def list_drives(db: Session, plan_id: int) -> list[DriveRecord]:
    """The plan's drives, oldest first, their columns not read."""
    return list(db.scalars(select(DriveRecord).where(DriveRecord.plan_id == plan_id).order_by(DriveRecord.id)))


def get_drive(db: Session, plan_id: int, drive_id: int, with_columns: bool = False) -> DriveRecord:
    query = select(DriveRecord).where(DriveRecord.id == drive_id, DriveRecord.plan_id == plan_id)
    if with_columns:
        query = query.options(undefer(DriveRecord.columns))
    record = db.scalar(query) if storable(drive_id) else None
    if record is None:
        raise NotFoundError(f"no drive {drive_id} in plan {plan_id}", field="drive_id")
    return record


def delete_drive(db: Session, record: DriveRecord) -> None:
    db.delete(record)
    db.flush()


def drives_on_terrain(db: Session, terrain_id: int, with_columns: bool = False,
                      ids=None) -> list[tuple[DriveRecord, PlanRecord]]:
    """Every drive of every plan on a terrain (the campaign's traverse), oldest first, with its plan;
    only those of ``ids`` if given (e.g. one rover's, whose telemetry is read)."""
    query = (select(DriveRecord, PlanRecord).join(PlanRecord, PlanRecord.id == DriveRecord.plan_id)
             .where(PlanRecord.terrain_id == terrain_id).order_by(DriveRecord.id))
    if ids is not None:
        query = query.where(DriveRecord.id.in_(list(ids)))
    if with_columns:
        query = query.options(undefer(DriveRecord.columns))
    return [(d, p) for d, p in db.execute(query)]
