from fastapi import APIRouter, Body

from ...plans.repair import Proposal, RepairIn
from ..deps import DbSession, Runner, ScientistPlan

router = APIRouter(tags=["repair"])


@router.post("/api/plans/{plan_id}/repair")
def repair(plan: ScientistPlan, db: DbSession, runner: Runner, data: RepairIn | None = Body(None)) -> Proposal:
    """Propose a safe path between the plan's start and goal; nothing is stored (accept it with PUT waypoints)."""
    return runner.repair(db, plan, data)
