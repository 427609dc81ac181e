"""Terrains, plans, hazards and the change log; every plan change bumps its revision atomically."""
from __future__ import annotations

from sqlalchemy import false, func, insert, select, true, update
from sqlalchemy.orm import Session

from ..errors import ConflictError, NotFoundError
from .values import storable
from .models import HazardRecord, PlanEvent, PlanMember, PlanRecord, TerrainRecord, User, utcnow
from .notify import account_changed, notify
from .drives import DRIVE_ADDED, DRIVE_DELETED


def add_terrain(db: Session, **fields) -> TerrainRecord:
    record = TerrainRecord(**fields)
    db.add(record)
    db.flush()
    return record


def get_terrain(db: Session, terrain_id: int) -> TerrainRecord:
    record = db.get(TerrainRecord, terrain_id) if storable(terrain_id) else None
    if record is None:
        raise NotFoundError(f"no terrain {terrain_id}", field="terrain_id")
    return record


def list_terrains(db: Session) -> list[TerrainRecord]:
    return list(db.scalars(select(TerrainRecord).order_by(TerrainRecord.id)))


def preparing_terrain_ids(db: Session) -> list[int]:
    """Ids of the terrains whose tile files are still to be prepared."""
    return list(db.scalars(select(TerrainRecord.id).where(TerrainRecord.status == "preparing")
                           .order_by(TerrainRecord.id)))


def delete_terrain(db: Session, record: TerrainRecord) -> None:
    """Remove a terrain no plan uses (a registration whose preparation failed in the foreground)."""
    db.delete(record)
    db.flush()


def add_plan(db: Session, **fields) -> PlanRecord:
    record = PlanRecord(revision=1, **fields)
    db.add(record)
    db.flush()
    return record


def get_plan(db: Session, plan_id: int) -> PlanRecord:
    record = db.get(PlanRecord, plan_id) if storable(plan_id) else None
    if record is None:
        raise NotFoundError(f"no plan {plan_id}", field="plan_id")
    return record


def list_plans(db: Session) -> list[PlanRecord]:
    return list(db.scalars(select(PlanRecord).order_by(PlanRecord.id)))


def delete_plan(db: Session, plan: PlanRecord) -> None:
    db.delete(plan)
    db.flush()


def bump_revision(db: Session, plan: PlanRecord, based_on: int | None) -> int:
    """Advance the plan's revision, refusing a write based on a stale one.

    One conditional UPDATE, so two writers racing on the same revision cannot
    both win, on SQLite or PostgreSQL alike.
    """
    query = update(PlanRecord).where(PlanRecord.id == plan.id)
    if based_on is not None:
        query = query.where(PlanRecord.revision == based_on if storable(based_on) else false())
    result = db.execute(query.values(revision=PlanRecord.revision + 1, updated_at=utcnow())
                        .execution_options(synchronize_session=False))
    if result.rowcount != 1 and db.scalar(select(PlanRecord.id).where(PlanRecord.id == plan.id)) is None:
        raise NotFoundError(f"plan {plan.id} was deleted meanwhile", field="plan_id")  # by a concurrent write
    db.refresh(plan)
    if result.rowcount != 1:
        raise ConflictError(f"the plan changed since revision {based_on}; it is now at {plan.revision}",
                            current_revision=plan.revision)
    return plan.revision


def set_status(db: Session, plan: PlanRecord, values: dict, **expected) -> bool:
    """Write the plan's status columns ``values`` if each column named in ``expected`` holds its value
    (a tuple: one of them); True if it did.

    One conditional UPDATE, like :func:`bump_revision`: of two racing changes of the status (two sends
    of one approval, an approval and an edit) one finds the plan no longer as it expected. The plan is
    read again either way, so the caller sees the status that won.

    Examples
    --------
    >>> set_status(db, plan, {"status": "sent"}, revision=12, status=("approved",))   # doctest: +SKIP
    True
    """
    query = update(PlanRecord).where(PlanRecord.id == plan.id)
    for name, value in expected.items():
        column = getattr(PlanRecord, name)
        if isinstance(value, tuple):
            query = query.where(column.in_(value))
        elif isinstance(value, int) and not storable(value):
            query = query.where(false())
        else:
            query = query.where(column.is_(None) if value is None else column == value)
    result = db.execute(query.values(**values).execution_options(synchronize_session=False))
    if result.rowcount != 1 and db.scalar(select(PlanRecord.id).where(PlanRecord.id == plan.id)) is None:
        raise NotFoundError(f"plan {plan.id} was deleted meanwhile", field="plan_id")
    db.refresh(plan)
    return result.rowcount == 1


def log_event(db: Session, plan: PlanRecord, kind: str, payload: dict, author: str) -> PlanEvent:
    event = PlanEvent(plan_id=plan.id, revision=plan.revision, kind=kind, payload=payload, author=author)
    db.add(event)
    db.flush()
    notify(db, plan.id)
    return event


# The kind of the events that change a plan's status (plans/status.py): logged at the revision they
# concern, they make no revision, so they never answer "who made revision N".
STATUS_EVENT = "plan_status"
NO_REVISION_EVENTS = (STATUS_EVENT, DRIVE_ADDED, DRIVE_DELETED)  # a drive stored or deleted (storage/drives.py)


def event_at(db: Session, plan_id: int, revision: int) -> PlanEvent | None:
    """The change that made ``revision`` of the plan (who, what, when)."""
    return db.scalar(select(PlanEvent).where(PlanEvent.plan_id == plan_id, PlanEvent.revision == revision,
                                             PlanEvent.kind.not_in(NO_REVISION_EVENTS))
                     .order_by(PlanEvent.id.desc()).limit(1))


def newest_event_id(db: Session, plan_id: int) -> int:
    """The id of the plan's newest event (0: none)."""
    return db.scalar(select(func.max(PlanEvent.id)).where(PlanEvent.plan_id == plan_id)) or 0


def events_up_to(db: Session, plan_id: int, revision: int) -> list[PlanEvent]:
    """The plan's events up to and including ``revision``, in order."""
    return list(db.scalars(select(PlanEvent).where(PlanEvent.plan_id == plan_id, PlanEvent.revision <= revision)
                           .order_by(PlanEvent.id)))


def events_before(db: Session, plan_id: int, revision: int | None, limit: int) -> list[PlanEvent]:
    """At most ``limit`` of the plan's events, newest first, older than ``revision`` if given."""
    query = select(PlanEvent).where(PlanEvent.plan_id == plan_id)
    if revision is not None:
        query = query.where(PlanEvent.revision < revision if storable(revision) else true())
    return list(db.scalars(query.order_by(PlanEvent.id.desc()).limit(limit)))


def events_after(db: Session, plan_id: int, event_id: int) -> list[PlanEvent]:
    if not storable(event_id):  # after an id beyond any there can be
        return []
    return list(db.scalars(select(PlanEvent).where(PlanEvent.plan_id == plan_id, PlanEvent.id > event_id)
                           .order_by(PlanEvent.id)))


def get_hazard(db: Session, plan: PlanRecord, hazard_id: int) -> HazardRecord:
    record = db.get(HazardRecord, hazard_id) if storable(hazard_id) else None
    if record is None or record.plan_id != plan.id:
        raise NotFoundError(f"no hazard {hazard_id} in plan {plan.id}", field="hazard_id")
    return record


def add_hazard(db: Session, plan: PlanRecord, **fields) -> HazardRecord:
    record = HazardRecord(plan_id=plan.id, **fields)
    db.add(record)
    db.flush()
    return record


def add_hazards(db: Session, plan: PlanRecord, rows: list[dict]) -> list[int]:
    """Many hazards (an import) as one bulk INSERT, without an ORM object each; returns their ids in order."""
    if not rows:
        return []
    now = utcnow()
    values = [{"plan_id": plan.id, "created_at": now, "updated_at": now, **fields} for fields in rows]
    ids = list(db.scalars(insert(HazardRecord).returning(HazardRecord.id, sort_by_parameter_order=True), values))
    db.expire(plan, ["hazards"])
    return ids


def delete_hazard(db: Session, record: HazardRecord) -> None:
    db.delete(record)
    db.flush()


def member_role(db: Session, plan_id: int, user_id: int) -> str | None:
    return db.scalar(select(PlanMember.role).where(PlanMember.plan_id == plan_id, PlanMember.user_id == user_id))


def set_member(db: Session, plan_id: int, user_id: int, role: str) -> None:
    record = db.scalar(select(PlanMember).where(PlanMember.plan_id == plan_id, PlanMember.user_id == user_id))
    if record is None:
        db.add(PlanMember(plan_id=plan_id, user_id=user_id, role=role))
    else:
        record.role = role
    db.flush()
    account_changed(db, user_id)  # the user's open sockets on the plan take their new role


def remove_member(db: Session, plan_id: int, user_id: int) -> bool:
    record = db.scalar(select(PlanMember).where(PlanMember.plan_id == plan_id, PlanMember.user_id == user_id))
    if record is None:
        return False
    db.delete(record)
    account_changed(db, user_id)
    return True


def members(db: Session, plan_id: int) -> list[tuple[str, str]]:
    rows = db.execute(select(User.username, PlanMember.role).join(User, User.id == PlanMember.user_id)
                      .where(PlanMember.plan_id == plan_id).order_by(User.username))
    return [(name, role) for name, role in rows]
