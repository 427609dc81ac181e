from typing import Literal

from fastapi import APIRouter, Request, Response
from pydantic import BaseModel, ConfigDict

from ...plans import service
from ...plans.presentation import plan_out
from ...plans.payloads import Member, MemberRemoved, PlanDeleted, Waypoints
from ...plans.schema import Change, Plan, PlanCreate, PlanUpdate, WaypointsIn
from ...plans.state import PlanState
from ...storage import plans as store
from ..encoded import ARROW_TOO, encoded_json
from ..resource_headers import LOCATED, VERSIONED, located, tagged
from ..deps import (CurrentUser, DbSession, IfMatch, Notify, PlanDep, Planner, PlannerPlan, PlanTerrain,
                    Runner, ScientistPlan, Viewer, based_on)

router = APIRouter(prefix="/api/plans", tags=["plans"])


@router.get("")
def list_plans(db: DbSession, _user: Viewer) -> list[Plan]:
    return [plan_out(p) for p in store.list_plans(db)]


@router.post("", status_code=201, responses=LOCATED)
def create_plan(data: PlanCreate, db: DbSession, user: Planner, response: Response) -> Plan:
    plan = plan_out(service.create_plan(db, data, user))
    located(response, f"/api/plans/{plan.id}")
    return plan


@router.get("/{plan_id:int}", responses=VERSIONED)  # int: /api/plans/import is not a plan id
def get_plan(plan: PlanDep, response: Response) -> Plan:
    tagged(response, plan.revision)
    return plan_out(plan)


@router.patch("/{plan_id:int}")
def update_plan(plan: PlannerPlan, data: PlanUpdate, db: DbSession, user: CurrentUser, header: IfMatch,
                notify: Notify) -> Plan:
    notify.after_commit(service.update_plan(db, plan, data, based_on(header, data.revision), user))
    return plan_out(plan)


@router.delete("/{plan_id:int}")
def delete_plan(plan: PlannerPlan, db: DbSession, header: IfMatch) -> PlanDeleted:
    """Delete the plan with its hazards, waypoints and history (needs the revision it is based on)."""
    service.delete_plan(db, plan, header)
    return PlanDeleted(deleted=plan.id)


@router.get("/{plan_id}/state", response_model=PlanState, responses={200: {**VERSIONED[200], **ARROW_TOO[200]}})
def get_plan_state(plan: PlanDep, db: DbSession, runner: Runner, request: Request) -> Response:
    """The plan, its hazards, its waypoints and its simulation, all of one revision: a plan opened in one
    request. Each part equals the separate resource read at that revision."""
    response = encoded_json(request, runner.state(db, plan))
    tagged(response, plan.revision)
    return response


@router.get("/{plan_id}/waypoints", responses=VERSIONED)
def get_waypoints(plan: PlanDep, response: Response) -> Waypoints:
    tagged(response, plan.waypoints_version)
    return Waypoints(waypoints=plan.waypoints, revision=plan.revision, version=plan.waypoints_version)


@router.put("/{plan_id}/waypoints")
def set_waypoints(plan: ScientistPlan, terrain: PlanTerrain, data: WaypointsIn, db: DbSession, user: CurrentUser,
                  header: IfMatch, notify: Notify) -> Change:
    notify.after_commit(service.set_waypoints(db, plan, terrain, data, based_on(header, data.revision), user))
    return Change(revision=plan.revision, plan_id=plan.id, waypoints=plan.waypoints)


class MemberIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    role: Literal["viewer", "scientist", "planner"]


@router.get("/{plan_id}/members")
def list_members(plan: PlanDep, db: DbSession) -> list[Member]:
    """Roles granted on this plan, on top of each user's global role."""
    return service.list_members(db, plan)


@router.put("/{plan_id}/members/{username}")
def set_member(plan: PlannerPlan, username: str, data: MemberIn, db: DbSession) -> Member:
    return service.set_member(db, plan, username, data.role)


@router.delete("/{plan_id}/members/{username}")
def remove_member(plan: PlannerPlan, username: str, db: DbSession) -> MemberRemoved:
    return service.remove_member(db, plan, username)
