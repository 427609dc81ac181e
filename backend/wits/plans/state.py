"""A plan's whole state in one answer: the plan, its hazards, its waypoints and its simulation, all of one
revision (``GET /api/plans/{id}/state``, docs/design.md §8).

Opening a plan is then one request instead of four, and what it shows cannot mix revisions: the
records are read in one database session and the simulation is the runner's for that revision. The
simulation travels as the runner's encoded JSON, spliced in, not decoded and encoded again.
"""
from __future__ import annotations

from pydantic import BaseModel

from ..traverse.settings import Waypoint
from .schema import Hazard, Plan
from .simulation import Simulation


class PlanState(BaseModel):
    """The plan, its hazards and waypoints, and the simulation, all at ``revision``.

    Each part equals the separate resource read at that revision (``GET /api/plans/{id}``,
    ``…/hazards``, ``…/waypoints``, ``…/simulation``).
    """

    revision: int
    plan: Plan
    hazards: list[Hazard]
    waypoints: list[Waypoint]
    simulation: Simulation


class _Head(BaseModel):
    # PlanState without its simulation, which is spliced in as bytes.
    revision: int
    plan: Plan
    hazards: list[Hazard]
    waypoints: list[Waypoint]


def state_json(plan: Plan, hazards: list[Hazard], waypoints: list[Waypoint], simulation: bytes) -> bytes:
    """The :class:`PlanState` JSON of these parts; ``simulation`` is the simulation's JSON as it is sent.

    Examples
    --------
    >>> from datetime import datetime, timezone
    >>> from wits.traverse.settings import PlanSettings
    >>> now = datetime(2026, 1, 1, tzinfo=timezone.utc)
    >>> plan = Plan(id=3, name="p", terrain_id=1, rover="m2020", settings=PlanSettings(), revision=4,
    ...             created_at=now, updated_at=now)
    >>> body = state_json(plan, [], [], b'{"samples":null,"segments":[],"violations":[],"summary":null,'
    ...                                 b'"hazards":[],"turns":[],"revision":4,"message":"no route"}')
    >>> state = PlanState.model_validate_json(body)
    >>> state.revision, state.plan.id, state.simulation.message
    (4, 3, 'no route')
    """
    head = _Head(revision=plan.revision, plan=plan, hazards=hazards, waypoints=waypoints).model_dump_json()
    return b"".join([head[:-1].encode(), b',"simulation":', simulation, b"}"])
