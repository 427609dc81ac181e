from typing import Literal

from fastapi import APIRouter, Request
from pydantic import BaseModel, ConfigDict

from ...errors import NotFoundError
from ...storage import accounts as users

from ...plans import service
from ...plans.schema import Change, Plan, PlanCreate, PlanUpdate, Waypoint, WaypointsIn
from ...storage import plans as store
from ..deps import (CurrentUser, DbSession, IfMatch, PlanDep, Planner,
                    PlannerPlan, ScientistPlan, Viewer, based_on, terrain_for)

router = APIRouter(prefix="/api/plans", tags=["plans"])


@router.get("")
def list_plans(db: DbSession, _user: Viewer) -> list[Plan]:
    return [service.plan_out(p) for p in store.list_plans(db)]


@router.post("", status_code=201)
def create_plan(data: PlanCreate, db: DbSession, user: Planner) -> Plan:
    return service.plan_out(service.create_plan(db, data, user))


@router.get("/{plan_id:int}")  # int: /api/plans/import is not a plan id
def get_plan(plan: PlanDep) -> Plan:
    return service.plan_out(plan)


@router.patch("/{plan_id:int}")
def update_plan(plan: PlannerPlan, data: PlanUpdate, db: DbSession, user: CurrentUser, header: IfMatch,
                request: Request) -> Plan:
    event = service.update_plan(db, plan, data, based_on(header, data.revision), user)
    request.state.event = event
    return service.plan_out(plan)


@router.delete("/{plan_id:int}")
def delete_plan(plan: PlannerPlan, db: DbSession, header: IfMatch) -> dict:
    """Delete the plan with its hazards, waypoints and history (needs the revision it is based on)."""
    service.delete_plan(db, plan, header)
    return {"deleted": plan.id}


@router.get("/{plan_id}/waypoints")
def get_waypoints(plan: PlanDep) -> dict:
    return {"waypoints": [Waypoint(**w) for w in plan.waypoints], "revision": plan.revision}


@router.put("/{plan_id}/waypoints")
def set_waypoints(plan: ScientistPlan, data: WaypointsIn, db: DbSession, user: CurrentUser, header: IfMatch,
                  request: Request) -> Change:
    terrain = terrain_for(request, db, plan.terrain_id)
    request.state.event = service.set_waypoints(db, plan, terrain, data, based_on(header, data.revision), user)
    return Change(revision=plan.revision, plan_id=plan.id)


class MemberIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    role: Literal["viewer", "scientist", "planner"]


@router.get("/{plan_id}/members")
def list_members(plan: PlanDep, db: DbSession) -> list[dict]:
    """Roles granted on this plan, on top of each user's global role."""
    return [{"username": name, "role": role} for name, role in store.members(db, plan.id)]


@router.put("/{plan_id}/members/{username}")
def set_member(plan: PlannerPlan, username: str, data: MemberIn, db: DbSession) -> dict:
    user = users.get_user(db, username)
    if user is None:
        raise NotFoundError(f"no user {username!r}", field="username")
    store.set_member(db, plan.id, user.id, data.role)
    return {"username": username, "role": data.role}


@router.delete("/{plan_id}/members/{username}")
def remove_member(plan: PlannerPlan, username: str, db: DbSession) -> dict:
    user = users.get_user(db, username)
    if user is None or not store.remove_member(db, plan.id, user.id):
        raise NotFoundError(f"{username!r} has no role on plan {plan.id}", field="username")
    return {"removed": username}
