from fastapi import APIRouter, Body

from ...plans.detection import DetectIn, DetectOut
from ..deps import DbSession, Runner, ScientistPlan

router = APIRouter(tags=["detection"])


@router.post("/api/plans/{plan_id}/detect")
def detect(plan: ScientistPlan, db: DbSession, runner: Runner, data: DetectIn | None = Body(None)) -> DetectOut:
    """Suggested hazards from the plan's DEM for its rover (steps, slopes, rough ground, rocks); nothing is
    stored. Accept one by posting it to ``/api/plans/{id}/hazards`` with ``"source": "auto"``."""
    return runner.detect(db, plan, data)
