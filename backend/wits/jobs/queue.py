"""Jobs: long work run in the background with progress, cancel and a per-user limit (docs/design.md §8.7).

``POST /api/jobs`` takes one of :data:`JobIn`'s kinds; the job is stored ``queued`` in the same
transaction, and a runner (jobs/runner.py) takes it after the commit. Each kind's own model caps
what one job may ask for (a clear 422 beyond it).
"""
from __future__ import annotations

import os

from ..errors import NotFoundError, RateLimitedError
from ..storage import job_queue
from ..storage import jobs as store
from ..storage.models import utcnow
from .schema import PLAN_KINDS, ROLE_OF_KIND, JobIn, JobOut, SyntheticTerrainJob

__all__ = ["JobIn", "JobOut", "PLAN_KINDS", "ROLE_OF_KIND", "SyntheticTerrainJob", "cancel", "job_out",
           "jobs_per_user", "store_job", "submit", "visible"]


def jobs_per_user() -> int:
    """How many jobs one user may have queued or running at once (``WITS_JOBS_PER_USER``, default 2)."""
    return max(1, int(os.environ.get("WITS_JOBS_PER_USER", "2")))


def _link(kind: str, result: dict | None) -> str | None:
    if not result:
        return None
    if kind == "drive" and "drive_id" in result:
        return f"/api/plans/{result['plan_id']}/drives/{result['drive_id']}"
    return f"/api/terrains/{result['terrain_id']}" if kind in ("synthetic_terrain", "prepare_terrain") else None


def job_out(record) -> JobOut:
    return JobOut(id=record.id, kind=record.kind, state=record.state, progress=record.progress,
                  params=record.params, result=record.result, result_url=_link(record.kind, record.result),
                  error=record.error, cancel_requested=record.cancel_requested, attempts=record.attempts,
                  plan_id=record.plan_id, runner=record.worker, created_at=record.created_at, started_at=record.started_at,
                  finished_at=record.finished_at)


def submit(db, data, user):
    """Store a new ``queued`` job of ``data`` for ``user``, unless they already have as many as allowed (429)."""
    limit = jobs_per_user()
    if store.active_count(db, user.id) >= limit:
        raise RateLimitedError(f"you have {limit} jobs queued or running; wait for one to end, or cancel one",
                               retry_after=5, field="kind")
    return store_job(db, data, user.id)


def store_job(db, data, user_id: int | None):
    """Store and enqueue a new ``queued`` job of ``data`` for ``user_id``, whatever their limit (``submit``
    checks it; a terrain's preparation is queued anyway, jobs/preparations.py).

    A ``prepare_terrain`` job prepares its terrain again: one whose preparation failed or was cancelled
    (terrains/preparation.py ``reopen``).
    """
    if data.kind == "prepare_terrain":
        from ..terrains.preparation import reopen

        reopen(db, data.terrain_id)
    record = store.add_job(db, kind=data.kind, params=data.model_dump(exclude={"kind", "plan_id"}),
                           user_id=user_id, plan_id=getattr(data, "plan_id", None),
                           terrain_id=getattr(data, "terrain_id", None))
    job_queue.enqueue(db, record.id)  # PostgreSQL: in this transaction, so it is queued exactly if it is stored
    return record


def visible(db, job_id: int, user):
    """The job, if it is the user's own (or the user is an admin); otherwise it does not exist for them."""
    record = store.get_job(db, job_id)
    if record.user_id != user.id and user.role != "admin":
        raise NotFoundError(f"no job {job_id}", field="job_id")
    return record


def cancel(db, record) -> None:
    """A queued job ends now; a running one stops at its next step (its runner sees the request)."""
    if record.state == "queued":
        record.state = "cancelled"
        record.finished_at = utcnow()
    elif record.state == "running":
        record.cancel_requested = True
