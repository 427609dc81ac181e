"""Slip, calibrated (docs/telemetry.md "Slip"): the slip model a plan's rover has on its terrain, fitted
from the drives stored there, the plan's predicted positions with their ellipses, and the campaign's
traverse (every executed drive on a terrain)."""
from __future__ import annotations

from fastapi import APIRouter, Response

from ...drives.calibration import fit_for, prediction_for
from ...drives.continuing import traverse
from ...drives.schema import Prediction, SlipFit, TraverseTrack
from ...storage import plans as store
from ..deps import DbSession, PlanDep, Runner, Viewer

router = APIRouter(tags=["calibration"])


@router.get("/api/plans/{plan_id:int}/slip")
def slip_fit(plan: PlanDep, db: DbSession, runner: Runner, response: Response) -> SlipFit:
    """The slip model of the plan's rover on its terrain, from every drive stored there with that rover:
    its coefficients and spread, the measurements binned by slope, its curve, the error growth.
    ``X-Cache: hit`` when this set of drives was fitted before (a new drive fits anew)."""
    calibration = fit_for(db, runner, plan)
    response.headers["X-Cache"] = "hit" if calibration.cached else "miss"
    return calibration.fit


@router.get("/api/plans/{plan_id:int}/prediction")
def prediction(plan: PlanDep, db: DbSession, runner: Runner, response: Response) -> Prediction:
    """Where the rover is expected at each waypoint (its current revision) once it slips as fitted: the
    along-track shortfall, the position and a 95 % ellipse growing with the distance driven. ``X-Cache``
    as for ``…/slip``, of its fit."""
    made, cached = prediction_for(db, runner, plan)
    response.headers["X-Cache"] = "hit" if cached else "miss"
    return made


@router.get("/api/terrains/{terrain_id:int}/traverse")
def terrain_traverse(terrain_id: int, db: DbSession, _user: Viewer) -> list[TraverseTrack]:
    """Every executed drive of every plan on the terrain, oldest first, labelled by plan and sol."""
    store.get_terrain(db, terrain_id)  # 404 naming it when there is none
    return traverse(db, terrain_id)
