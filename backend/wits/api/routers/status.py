"""A plan's status: approve a revision, withdraw the approval, send the approved revision to the rover
(docs/approval.md). The rules are plans/status.py and jobs/drives.py."""
from fastapi import APIRouter, Response

from ...jobs import drives
from ...jobs.schema import DriveSent
from ...plans import status
from ...plans.status_schema import ApprovalIn, PlanStatus, SendIn
from ..deps import DbSession, Notify, PlanDep, PlannerPlan, CurrentUser
from ..resource_headers import LOCATED, located

router = APIRouter(prefix="/api/plans/{plan_id}", tags=["status"])

REFUSED = {409: {"description": "stale_revision: the revision named is not the plan's current one; wrong_status: "
                                "the plan's status does not allow it (the error's plan_status says which it is)"}}


@router.get("/status")
def get_status(plan: PlanDep) -> PlanStatus:
    """Draft, approved (which revision, by whom, when), sent (which revision, its drive job) or executed."""
    return status.status_out(plan)


@router.post("/approval", responses=REFUSED)
def approve(plan: PlannerPlan, data: ApprovalIn, db: DbSession, user: CurrentUser, notify: Notify) -> PlanStatus:
    """Planner on the plan: approve ``revision``, the plan's current one, of a draft. An edit after it makes
    the plan a draft again."""
    notify.after_commit(status.approve(db, plan, data.revision, user))
    return status.status_out(plan)


@router.delete("/approval", responses=REFUSED)
def withdraw(plan: PlannerPlan, db: DbSession, user: CurrentUser, notify: Notify) -> PlanStatus:
    """Planner on the plan: withdraw the approval of an approved (not yet sent) plan; it is a draft again."""
    notify.after_commit(status.withdraw(db, plan, user))
    return status.status_out(plan)


@router.post("/send", status_code=202, responses={202: LOCATED[201], **REFUSED,
                                                  429: {"description": "the caller's jobs are at their limit"}})
def send(plan: PlannerPlan, data: SendIn, db: DbSession, user: CurrentUser, notify: Notify,
         response: Response) -> DriveSent:
    """Planner on the plan: send the approved revision (the current one) to the rover as a ``drive`` job;
    202 with the status (``sent``) and the job (``Location``: poll it, or follow the plan's event socket)."""
    answer, event = drives.send(db, plan, data.revision, user)
    notify.after_commit(event)
    notify.job_queued()
    located(response, f"/api/jobs/{answer.job.id}")
    return answer
