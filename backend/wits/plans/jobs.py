"""Jobs: long work run in the background with progress, cancel and a per-user limit (docs/design.md §8.7).

``POST /api/jobs`` takes one of :data:`JobIn`'s kinds; the job is stored ``queued`` in the same
transaction, and a runner (plans/job_runner.py) takes it after the commit. Each kind's own model caps
what one job may ask for (a clear 422 beyond it).
"""
from __future__ import annotations

import os
from datetime import datetime
from typing import Annotated, Literal, Union

from pydantic import BaseModel, Field, ValidationInfo, field_validator

from ..errors import NotFoundError, RateLimitedError
from ..storage import jobs as store
from ..storage.models import utcnow
from ..traverse.settings import JsonInt, StrictIn
from .schema import NO_NUL

JOB_MAX_SYNTHETIC_M = 2000.0
JOB_MAX_SYNTHETIC_SIDE = 8192  # cells a side: 67 M cells, 268 MB of float32


def jobs_per_user() -> int:
    """How many jobs one user may have queued or running at once (``WITS_JOBS_PER_USER``, default 2)."""
    return max(1, int(os.environ.get("WITS_JOBS_PER_USER", "2")))


class SyntheticTerrainJob(StrictIn):
    """A synthetic terrain too big for one request (up to 2000 m and 8192 cells a side), with its tiles."""

    kind: Literal["synthetic_terrain"]
    name: str = Field("Synthetic Mars terrain", min_length=1, max_length=200, pattern=NO_NUL)
    seed: JsonInt = Field(0, ge=0, le=2**31 - 1)
    size_m: float = Field(gt=1, le=JOB_MAX_SYNTHETIC_M, description="side of the square terrain [m]")
    cell_size: float = Field(0.1, ge=0.02, le=10, description=f"cell side [m]; size_m / cell_size is at most "
                                                              f"{JOB_MAX_SYNTHETIC_SIDE} cells")

    @field_validator("cell_size")
    @classmethod
    def _cells(cls, cell_size: float, info: ValidationInfo) -> float:
        size = info.data.get("size_m")
        if size is not None and size / cell_size > JOB_MAX_SYNTHETIC_SIDE + 0.5:
            raise ValueError(f"size_m / cell_size is {size / cell_size:.0f} cells a side; a job makes at most "
                             f"{JOB_MAX_SYNTHETIC_SIDE}: choose a larger cell_size")
        return cell_size


JobIn = Annotated[Union[SyntheticTerrainJob], Field(discriminator="kind")]

ROLE_OF_KIND = {"synthetic_terrain": "planner"}  # the role each kind needs (that of the same work done at once)


class JobOut(BaseModel):
    """A job: ``state`` queued → running → done | failed | cancelled, with ``progress`` 0–1 while it runs."""

    id: int
    kind: str
    state: Literal["queued", "running", "done", "failed", "cancelled"]
    progress: float = Field(ge=0, le=1)
    params: dict
    result: dict | None = Field(description="what it made (e.g. {terrain_id}), once done")
    result_url: str | None = Field(description="the API path of what it made, once done")
    error: str | None = Field(description="why it failed")
    cancel_requested: bool
    attempts: int = Field(description="how many times a runner started it (a job whose runner died is run again)")
    plan_id: int | None
    runner: str | None = Field(description="the runner holding it, '<pid>-<suffix>' (which process runs it)")
    created_at: datetime
    started_at: datetime | None
    finished_at: datetime | None


def _link(kind: str, result: dict | None) -> str | None:
    if not result:
        return None
    return f"/api/terrains/{result['terrain_id']}" if kind == "synthetic_terrain" else None


def job_out(record) -> JobOut:
    return JobOut(id=record.id, kind=record.kind, state=record.state, progress=record.progress,
                  params=record.params, result=record.result, result_url=_link(record.kind, record.result),
                  error=record.error, cancel_requested=record.cancel_requested, attempts=record.attempts,
                  plan_id=record.plan_id, runner=record.worker, created_at=record.created_at, started_at=record.started_at,
                  finished_at=record.finished_at)


def submit(db, data, user):
    """Store a new ``queued`` job of ``data`` for ``user``, unless they already have as many as allowed."""
    limit = jobs_per_user()
    if store.active_count(db, user.id) >= limit:
        raise RateLimitedError(f"you have {limit} jobs queued or running; wait for one to end, or cancel one",
                               retry_after=5, field="kind")
    return store.add_job(db, kind=data.kind, params=data.model_dump(exclude={"kind"}), user_id=user.id)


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
