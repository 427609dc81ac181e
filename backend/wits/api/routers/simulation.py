from fastapi import APIRouter, Request
from fastapi.responses import Response
from pydantic_core import to_json

from ...plans.export import plan_geojson
from ...plans.schema import SimulateIn
from ...plans.simulation import Simulation
from ...storage import plans as store
from ..deps import DbSession, PlanDep, Runner, Viewer
from ..encoded import ARROW_TOO, encoded_json

router = APIRouter(tags=["simulation"])

_GEOJSON = {200: {"content": {"application/geo+json": {"schema": {
    "type": "object", "description": "a GeoJSON FeatureCollection: hazards, waypoints, path, classified spans"}}}}}


@router.get("/api/plans/{plan_id}/export.geojson", response_class=Response, responses=_GEOJSON)
def export_geojson(plan: PlanDep, db: DbSession, runner: Runner) -> Response:
    """Hazards, waypoints, the path and its safe/risky/collision spans, in the terrain's CRS."""
    body = plan_geojson(plan, store.get_terrain(db, plan.terrain_id), runner.simulation(db, plan).data)
    # pydantic-core's encoder (Rust), as FastAPI uses for every typed answer: a 10^5-feature collection
    # is encoded in 0.12 s instead of json.dumps' 0.46 s. No NaN reaches a GeoJSON file: null instead.
    return Response(to_json(body, inf_nan_mode="null"), media_type="application/geo+json",
                    headers={"Content-Disposition": f'attachment; filename="plan-{plan.id}.geojson"'})


@router.get("/api/plans/{plan_id}/simulation", response_model=Simulation, responses=ARROW_TOO)
def plan_simulation(plan: PlanDep, db: DbSession, runner: Runner, request: Request) -> Response:
    """The plan's simulation at its current revision (computed, encoded and compressed once per revision).

    ``X-Cache: hit`` when it was made before this request asked: after a change, the server makes it
    for the web-app sockets following the plan, which all ask for it at once."""
    made = runner.simulation_made(plan)
    response = encoded_json(request, runner.simulation(db, plan))
    response.headers["X-Cache"] = "hit" if made else "miss"
    return response


@router.post("/api/simulate", response_model=Simulation, responses=ARROW_TOO)
def simulate_stateless(data: SimulateIn, db: DbSession, runner: Runner, _user: Viewer, request: Request) -> Response:
    """``wits.simulate`` over HTTP, on a stored terrain; nothing is saved."""
    return encoded_json(request, runner.simulate(db, data))
