from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse, Response

from ...plans.export import plan_geojson
from ...plans.simulation import simulate_plan, simulate_request
from ...plans.schema import SimulateIn
from ...storage import plans as store
from ..deps import DbSession, PlanDep, Viewer, terrain_for

router = APIRouter(tags=["simulation"])


@router.get("/api/plans/{plan_id}/export.geojson", response_class=Response,
            responses={200: {"content": {"application/geo+json": {"schema": {"type": "object"}}}}})
def export_geojson(plan: PlanDep, db: DbSession, request: Request) -> JSONResponse:
    """Hazards, waypoints, the path and its safe/risky/collision spans, in the terrain's CRS."""
    simulation = plan_simulation(plan, db, request)
    body = plan_geojson(plan, store.get_terrain(db, plan.terrain_id), simulation)
    return JSONResponse(body, media_type="application/geo+json",
                        headers={"Content-Disposition": f'attachment; filename="plan-{plan.id}.geojson"'})


@router.get("/api/plans/{plan_id}/simulation")
def plan_simulation(plan: PlanDep, db: DbSession, request: Request) -> dict:
    """The plan's simulation at its current revision (computed once per revision)."""
    key = (plan.id, plan.revision)
    cached = request.app.state.results.get(key)
    if cached is None:
        terrain = terrain_for(request, db, plan.terrain_id)
        cached = simulate_plan(plan, terrain)
        request.app.state.results.put(key, cached)
    return cached


@router.post("/api/simulate")
def simulate_stateless(data: SimulateIn, db: DbSession, request: Request, _user: Viewer) -> dict:
    """``wits.simulate`` over HTTP, on a stored terrain; nothing is saved."""
    return simulate_request(data, terrain_for(request, db, data.terrain_id))
