from fastapi import APIRouter, Response

from ...plans import service
from ...plans.presentation import hazard_out
from ...plans.payloads import Deleted, HazardWrite
from ...plans.schema import Hazard, HazardIn
from ...storage import plans as store
from ..resource_headers import LOCATED, VERSIONED, located, tagged
from ..deps import CurrentUser, DbSession, IfMatch, Notify, PlanDep, PlanTerrain, ScientistPlan, based_on

router = APIRouter(prefix="/api/plans/{plan_id}/hazards", tags=["hazards"])


@router.get("", responses=VERSIONED)
def list_hazards(plan: PlanDep, response: Response) -> list[Hazard]:
    tagged(response, plan.revision)
    return [hazard_out(h) for h in plan.hazards]


@router.post("", status_code=201, responses=LOCATED)
def add_hazard(plan: ScientistPlan, terrain: PlanTerrain, data: HazardIn, db: DbSession, user: CurrentUser,
               header: IfMatch, notify: Notify, response: Response) -> HazardWrite:
    hazard, event = service.add_hazard(db, plan, terrain, data, based_on(header, data.revision), user)
    notify.after_commit(event)
    located(response, f"/api/plans/{plan.id}/hazards/{hazard.id}")
    return HazardWrite(hazard=hazard_out(hazard), revision=plan.revision)


@router.get("/{hazard_id:int}", responses=VERSIONED)  # int: .../hazards/import is not a hazard id
def get_hazard(plan: PlanDep, hazard_id: int, db: DbSession, response: Response) -> Hazard:
    hazard = store.get_hazard(db, plan, hazard_id)
    tagged(response, hazard.version)
    return hazard_out(hazard)


@router.put("/{hazard_id:int}")
def update_hazard(plan: ScientistPlan, terrain: PlanTerrain, hazard_id: int, data: HazardIn, db: DbSession,
                  user: CurrentUser, header: IfMatch, notify: Notify) -> HazardWrite:
    hazard, event = service.update_hazard(db, plan, terrain, hazard_id, data, based_on(header, data.revision),
                                          user)
    notify.after_commit(event)
    return HazardWrite(hazard=hazard_out(hazard), revision=plan.revision)


@router.delete("/{hazard_id:int}")
def delete_hazard(plan: ScientistPlan, hazard_id: int, db: DbSession, user: CurrentUser, header: IfMatch,
                  notify: Notify) -> Deleted:
    notify.after_commit(service.delete_hazard(db, plan, hazard_id, header, user))
    return Deleted(deleted=hazard_id, revision=plan.revision)
