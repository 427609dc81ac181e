from typing import Annotated

from fastapi import APIRouter, Query, Request, Response
from pydantic import BaseModel, ConfigDict, Field

from ...plans import history
from ...plans.schema import JsonInt, Plan
from ...plans.presentation import plan_out
from ...plans.state import PlanState
from ..deps import CurrentUser, DbSession, IfMatch, Notify, PlanDep, PlannerPlan, PlanTerrain, Runner
from ..encoded import ARROW_TOO, encoded_json

router = APIRouter(prefix="/api/plans/{plan_id}", tags=["history"])


@router.get("/history")
def plan_history(plan: PlanDep, db: DbSession, before: Annotated[int | None, Query(ge=1)] = None,
                 limit: Annotated[int, Query(ge=1, le=1000)] = 200) -> list[history.HistoryEntry]:
    """The plan's changes from its event log, newest first (who, what, when, revision)."""
    return history.entries(db, plan, before, limit)


@router.get("/revisions/{revision}", response_model=PlanState, responses=ARROW_TOO)
def plan_at_revision(plan: PlanDep, revision: int, db: DbSession, runner: Runner, request: Request) -> Response:
    """The plan as it was at ``revision`` (its log replayed), with the simulation of that state: read only."""
    return encoded_json(request, runner.state(db, history.at_revision(db, plan, revision)))


class RestoreIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    from_revision: JsonInt = Field(ge=1, description="the past revision whose plan becomes the next revision")


@router.post("/restore")
def restore(plan: PlannerPlan, terrain: PlanTerrain, data: RestoreIn, db: DbSession, user: CurrentUser,
            header: IfMatch, notify: Notify) -> Plan:
    """Make the plan what it was at ``from_revision``, as one new revision (If-Match: the plan as you saw it;
    refused if anything changed since)."""
    notify.after_commit(history.restore(db, plan, terrain, data.from_revision, header, user))
    return plan_out(plan)
