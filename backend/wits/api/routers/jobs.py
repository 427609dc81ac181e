from fastapi import APIRouter, Response

from ...accounts import at_least
from ...errors import ForbiddenError
from ...jobs import queue as jobs
from ...storage import jobs as store
from ...storage import plans as plans_store
from ..deps import CurrentUser, DbSession, Notify, effective_role
from ..resource_headers import LOCATED, located

router = APIRouter(prefix="/api/jobs", tags=["jobs"])


TOO_MANY = {429: {"description": "the caller already has WITS_JOBS_PER_USER jobs queued or running (Retry-After)"},
            409: {"description": "prepare_terrain: the terrain is ready (exists) or being prepared (not_ready)"}}


@router.post("", status_code=202, responses={202: LOCATED[201], **TOO_MANY})
def submit_job(data: jobs.JobIn, db: DbSession, user: CurrentUser, notify: Notify, response: Response) -> jobs.JobOut:
    """Start long work in the background: 202 with the job (``Location``: poll it for progress and the result).

    A user has at most ``WITS_JOBS_PER_USER`` (2) jobs queued or running (429 beyond); each kind needs
    the role its work needs done at once, and caps what one job may ask for (422 beyond it).
    """
    needed = jobs.ROLE_OF_KIND[data.kind]
    # A plan's job needs the role on that plan (a grant on it counts), as the same work done at once.
    role = effective_role(db, plans_store.get_plan(db, data.plan_id), user) if data.kind in jobs.PLAN_KINDS \
        else user.role
    if not at_least(role, needed):
        where = f" on plan {data.plan_id}" if data.kind in jobs.PLAN_KINDS else ""
        raise ForbiddenError(f"a {data.kind} job needs the {needed} role{where}; you are a {role}", field="kind")
    record = jobs.submit(db, data, user)
    notify.job_queued()  # the runner looks once the transaction has committed (api/deps.py)
    located(response, f"/api/jobs/{record.id}")
    return jobs.job_out(record)


@router.get("")
def list_jobs(db: DbSession, user: CurrentUser) -> list[jobs.JobOut]:
    """The caller's jobs, newest first (an admin's: everyone's)."""
    return [jobs.job_out(j) for j in store.jobs_of(db, None if user.role == "admin" else user.id)]


@router.get("/{job_id}")
def get_job(job_id: int, db: DbSession, user: CurrentUser) -> jobs.JobOut:
    """State, progress 0–1, the result and its link once done, or why it failed."""
    return jobs.job_out(jobs.visible(db, job_id, user))


@router.delete("/{job_id}")
def cancel_job(job_id: int, db: DbSession, user: CurrentUser) -> jobs.JobOut:
    """Cancel: a queued job ends at once, a running one at its next step (``cancel_requested`` until then)."""
    record = jobs.visible(db, job_id, user)
    jobs.cancel(db, record)
    return jobs.job_out(record)
