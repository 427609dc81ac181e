"""A plan's whole state in one answer: the plan, its hazards, its waypoints and its simulation, all of one
revision (``GET /api/plans/{id}/state``, docs/design.md §8).

Opening a plan is then one request instead of four, and what it shows cannot mix revisions: the
records are read in one database session and the simulation is the runner's for that revision. The
simulation travels as the runner's encoded JSON, spliced in, not decoded and encoded again.
"""
from __future__ import annotations

from pydantic import BaseModel, Field

from ..traverse.settings import Waypoint
from .schema import Hazard, Plan
from .simulation import Simulation


class PlanState(BaseModel):
    """The plan, its hazards and waypoints, and the simulation, all at ``revision``.

    Each part equals the separate resource read at that revision (``GET /api/plans/{id}``,
    ``…/hazards``, ``…/waypoints``, ``…/simulation``).
    """

    revision: int
    event_id: int = Field(description="the event that made this revision: open the event socket with "
                                      "?after=<event_id> to be told of every change after it")
    plan: Plan
    hazards: list[Hazard]
    waypoints: list[Waypoint]
    simulation: Simulation


class _Head(BaseModel):
    # PlanState without its simulation, which is spliced in as bytes.
    revision: int
    event_id: int
    plan: Plan
    hazards: list[Hazard]
    waypoints: list[Waypoint]


STATE_COLUMNS = ("simulation", "samples")  # where a state's sample columns sit (its Arrow form)


def state_head(plan: Plan, hazards: list[Hazard], waypoints: list[Waypoint], event_id: int = 0) -> bytes:
    """The JSON of a :class:`PlanState` without its simulation (the revision is the plan's)."""
    return _Head(revision=plan.revision, event_id=event_id, plan=plan, hazards=hazards,
                 waypoints=waypoints).model_dump_json().encode()


def state_json(head: bytes, simulation: bytes) -> bytes:
    """The :class:`PlanState` JSON of a :func:`state_head` and the simulation's JSON as it is sent.

    Examples
    --------
    >>> from datetime import datetime, timezone
    >>> from wits.traverse.settings import PlanSettings
    >>> now = datetime(2026, 1, 1, tzinfo=timezone.utc)
    >>> plan = Plan(id=3, name="p", terrain_id=1, rover="m2020", settings=PlanSettings(), revision=4, version=1,
    ...             settings_version=1, waypoints_version=1, created_at=now, updated_at=now)
    >>> body = state_json(state_head(plan, [], []), b'{"samples":null,"segments":[],"violations":[],'
    ...                   b'"summary":null,"hazards":[],"turns":[],"revision":4,"message":"no route"}')
    >>> state = PlanState.model_validate_json(body)
    >>> state.revision, state.plan.id, state.simulation.message
    (4, 3, 'no route')
    """
    return b"".join([head[:-1], b',"simulation":', simulation, b"}"])
