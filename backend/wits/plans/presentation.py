"""Plan records as the API shows them: a :class:`~wits.plans.schema.Plan`, its hazards, and the JSON a
change logs and a conflict answers (one form for the event log, the history and the conflicts)."""
from __future__ import annotations

from .inputs import rover_of
from .schema import Hazard, Plan, PlanSettings


def plan_out(record) -> Plan:
    return Plan(id=record.id, name=record.name, terrain_id=record.terrain_id, rover=rover_of(record),
                settings=PlanSettings(**record.settings), revision=record.revision, version=record.version,
                settings_version=record.settings_version, waypoints_version=record.waypoints_version,
                created_at=record.created_at, updated_at=record.updated_at)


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
