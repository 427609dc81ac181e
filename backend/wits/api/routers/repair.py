from fastapi import APIRouter, Body, Request

from ...plans.repair import RepairIn, RepairOut, repair_plan
from ..deps import DbSession, ScientistPlan, terrain_for

router = APIRouter(tags=["repair"])


@router.post("/api/plans/{plan_id}/repair")
def repair(plan: ScientistPlan, db: DbSession, request: Request, data: RepairIn | None = Body(None)) -> RepairOut:
    """Propose a safe path between the plan's start and goal; nothing is stored (accept it with PUT waypoints)."""
    return repair_plan(plan, terrain_for(request, db, plan.terrain_id), data)
