"""Route repair of a stored plan (``POST /api/plans/{id}/repair``): the proposal, never stored.

Accepting it is the client's ordinary ``PUT /api/plans/{id}/waypoints`` with the proposed
waypoints, at the revision the proposal was made for. :meth:`wits.plans.running.PlanRunner.repair`
runs it; here are the request and the answer.
"""
from __future__ import annotations

from pydantic import BaseModel, Field

from ..traverse.settings import StrictIn, Waypoint
from .simulation import SimulationSummary


class RepairIn(StrictIn):
    """What to keep of the plan's path; everything else comes from the plan (rover, settings, hazards)."""

    keep_waypoints: bool = Field(False, description="pass through every intermediate waypoint too")


class Proposal(BaseModel):
    """A proposed path (``ok``) or where and why there is none (``ok`` false: an answer, not an error).

    Accept it with ``PUT /api/plans/{id}/waypoints`` at ``revision``: a plan changed since refuses it.
    """

    ok: bool
    waypoints: list[Waypoint] = Field(description="the proposed path, start and goal included; [] when not ok")
    length_m: float | None = Field(None, description="length of the proposed path")
    original_length_m: float = Field(description="length of the plan's path")
    summary: SimulationSummary | None = Field(None, description="the simulation summary of the proposed path")
    blocked_at: Waypoint | None = Field(None, description="where the route is blocked, when not ok")
    message: str = Field("", description="why there is no path ('' when ok)")
    revision: int = Field(description="the plan revision the proposal was made for")


RepairOut = Proposal  # its former name


def proposal(fix, revision: int) -> Proposal:
    """The :class:`Proposal` of a :func:`wits.route.repair_route` result for the plan at ``revision``.

    Examples
    --------
    >>> from types import SimpleNamespace as Fix
    >>> p = proposal(Fix(ok=False, waypoints=[], length_m=None, original_length_m=12.0, result=None,
    ...                  blocked_at=(4.0, 5.0), message="no path around the rock"), revision=3)
    >>> p.ok, p.blocked_at.x, p.revision
    (False, 4.0, 3)
    """
    blocked = Waypoint(x=fix.blocked_at[0], y=fix.blocked_at[1]) if fix.blocked_at else None
    summary = SimulationSummary.model_validate(fix.result.summary) if fix.result is not None else None
    return Proposal(ok=fix.ok, waypoints=[Waypoint(x=x, y=y) for x, y in fix.waypoints], length_m=fix.length_m,
                    original_length_m=fix.original_length_m, summary=summary, blocked_at=blocked,
                    message=fix.message, revision=revision)
