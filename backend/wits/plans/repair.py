"""Route repair of a stored plan (``POST /api/plans/{id}/repair``): a proposal, never stored.

Accepting it is the client's ordinary ``PUT /api/plans/{id}/waypoints`` with the proposed
waypoints, at the revision the proposal was made for.
"""
from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from ..route import repair_route
from ..traverse import Hazard
from .schema import Waypoint


class RepairIn(BaseModel):
    """What to keep of the plan's path; everything else comes from the plan (rover, settings, hazards)."""

    model_config = ConfigDict(extra="forbid")

    keep_waypoints: bool = Field(False, description="pass through every intermediate waypoint too")


class RepairOut(BaseModel):
    """A proposed path (``ok``) or where and why there is none (``ok`` false: an answer, not an error)."""

    ok: bool
    waypoints: list[Waypoint] = Field(description="the proposed path, start and goal included; [] when not ok")
    length_m: float | None = Field(None, description="length of the proposed path")
    original_length_m: float = Field(description="length of the plan's path")
    summary: dict | None = Field(None, description="the simulation summary of the proposed path")
    blocked_at: Waypoint | None = Field(None, description="where the route is blocked, when not ok")
    message: str = Field("", description="why there is no path ('' when ok)")
    revision: int = Field(description="the plan revision the proposal was made for")


def repair_plan(plan, terrain, data: RepairIn | None) -> RepairOut:
    """Repair the plan's path on its terrain with its rover, hazards and settings.

    A plan with fewer than two waypoints is a :class:`wits.InputError` naming ``waypoints``.
    """
    data = data or RepairIn()
    rover = plan.rover.get("key") or plan.rover["geometry"]
    hazards = [Hazard(x=h.x, y=h.y, z=h.z, radius=h.radius, comment=h.comment) for h in plan.hazards]
    s = plan.settings
    fix = repair_route(terrain, rover, [(w["x"], w["y"]) for w in plan.waypoints], hazards, step=s["step"],
                       safe_distance=s["safe_distance"], collision_distance=s["collision_distance"], mode=s["mode"],
                       keep_waypoints=data.keep_waypoints)
    blocked = Waypoint(x=fix.blocked_at[0], y=fix.blocked_at[1]) if fix.blocked_at else None
    return RepairOut(ok=fix.ok, waypoints=[Waypoint(x=x, y=y) for x, y in fix.waypoints], length_m=fix.length_m,
                     original_length_m=fix.original_length_m,
                     summary=dict(fix.result.summary) if fix.result is not None else None,
                     blocked_at=blocked, message=fix.message, revision=plan.revision)
