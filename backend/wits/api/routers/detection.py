from fastapi import APIRouter, Body, Request

from ...plans.detection import DetectIn, DetectOut, detect_for_plan
from ..deps import DbSession, ScientistPlan, terrain_for

router = APIRouter(tags=["detection"])


@router.post("/api/plans/{plan_id}/detect")
def detect(plan: ScientistPlan, db: DbSession, request: Request, data: DetectIn | None = Body(None)) -> DetectOut:
    """Suggested hazards from the plan's DEM for its rover (steps, slopes, rough ground, rocks); nothing is
    stored. Accept one by posting it to ``/api/plans/{id}/hazards`` with ``"source": "auto"``."""
    return detect_for_plan(plan, terrain_for(request, db, plan.terrain_id), data)
