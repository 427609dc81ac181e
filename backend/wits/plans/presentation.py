"""Plan records as the API shows them: a :class:`~wits.plans.schema.Plan`, its hazards, and the JSON a
change logs and a conflict answers (one form for the event log, the history and the conflicts)."""
from __future__ import annotations

from .inputs import rover_of
from .schema import Hazard, Plan, PlanSettings
from .status_schema import StatusFields

STATUS_FIELDS = tuple(StatusFields.model_fields)


def status_fields(record) -> dict:
    """The status columns of a plan record that are set; a past revision (plans/history.py) has none: a
    draft (and its state is then named like the current plan's, when that is a draft at that revision).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> status_fields(SimpleNamespace(status="approved", approved_revision=4)), status_fields(SimpleNamespace())
    ({'status': 'approved', 'approved_revision': 4}, {'status': 'draft'})
    """
    fields = {k: getattr(record, k, None) for k in STATUS_FIELDS}
    return {"status": fields.pop("status") or "draft", **{k: v for k, v in fields.items() if v is not None}}


def plan_out(record) -> Plan:
    return Plan(id=record.id, name=record.name, terrain_id=record.terrain_id, rover=rover_of(record),
                settings=PlanSettings(**record.settings), revision=record.revision, version=record.version,
                settings_version=record.settings_version, waypoints_version=record.waypoints_version,
                created_at=record.created_at, updated_at=record.updated_at, **status_fields(record))


def hazard_out(record) -> Hazard:
    return Hazard(id=record.id, x=record.x, y=record.y, z=record.z, radius=record.radius, comment=record.comment,
                  source=record.source, author=record.author, version=record.version,
                  created_at=record.created_at, updated_at=record.updated_at)


def hazard_json(record) -> dict:
    """A hazard as the event log and a conflict carry it (what the history replays)."""
    return hazard_out(record).model_dump(mode="json")


def plan_now(plan) -> dict:
    """The plan as a conflict answer shows it: as it was before the refused write raised its revision."""
    return plan_out(plan).model_dump(mode="json") | {"revision": plan.revision - 1}
