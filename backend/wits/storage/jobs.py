"""The jobs table: submitted, claimed by one runner at a time, and finished (docs/design.md §8.7)."""
from __future__ import annotations

from datetime import timedelta

from sqlalchemy import func, select, update
from sqlalchemy.orm import Session

from ..errors import NotFoundError
from .models import JobRecord, utcnow
from .values import storable

ACTIVE = ("queued", "running")


def add_job(db: Session, **fields) -> JobRecord:
    record = JobRecord(**fields)
    db.add(record)
    db.flush()
    return record


def get_job(db: Session, job_id: int) -> JobRecord:
    record = db.get(JobRecord, job_id) if storable(job_id) else None
    if record is None:
        raise NotFoundError(f"no job {job_id}", field="job_id")
    return record


def jobs_of(db: Session, user_id: int | None, limit: int = 100) -> list[JobRecord]:
    """The newest jobs, of ``user_id`` only unless it is None (an admin's view)."""
    query = select(JobRecord).order_by(JobRecord.id.desc()).limit(limit)
    if user_id is not None:
        query = query.where(JobRecord.user_id == user_id)
    return list(db.scalars(query))


def preparations(db: Session, terrain_ids) -> dict[int, JobRecord]:
    """The newest preparation job of each of ``terrain_ids`` that has one."""
    ids = [i for i in terrain_ids if storable(i)]
    if not ids:
        return {}
    jobs = db.scalars(select(JobRecord).where(JobRecord.terrain_id.in_(ids), JobRecord.kind == "prepare_terrain")
                      .order_by(JobRecord.id))
    return {job.terrain_id: job for job in jobs}  # the newest last, so it stays


def active_count(db: Session, user_id: int) -> int:
    return db.scalar(select(func.count()).select_from(JobRecord)
                     .where(JobRecord.user_id == user_id, JobRecord.state.in_(ACTIVE))) or 0


def claim_next(db: Session, worker: str) -> int | None:
    """Take the oldest queued job for ``worker`` (one conditional UPDATE: two runners never both get it)."""
    for job_id in db.scalars(select(JobRecord.id).where(JobRecord.state == "queued").order_by(JobRecord.id).limit(5)):
        now = utcnow()
        taken = db.execute(update(JobRecord).where(JobRecord.id == job_id, JobRecord.state == "queued")
                           .values(state="running", worker=worker, started_at=now, heartbeat_at=now,
                                   attempts=JobRecord.attempts + 1).execution_options(synchronize_session=False))
        if taken.rowcount == 1:
            return job_id
    return None


def beat(db: Session, job_id: int, worker: str, progress: float) -> bool:
    """Record progress and that ``worker`` still runs the job; False if it no longer does (cancel asked,
    or the job was taken from a worker thought dead)."""
    result = db.execute(update(JobRecord).where(JobRecord.id == job_id, JobRecord.worker == worker,
                                                JobRecord.state == "running", JobRecord.cancel_requested.is_(False))
                        .values(progress=progress, heartbeat_at=utcnow()).execution_options(synchronize_session=False))
    return result.rowcount == 1


def still_wanted(db: Session, job_id: int, worker: str) -> bool:
    """Whether ``worker`` still runs the job and no cancel was asked (a read: no lock, no write)."""
    row = db.execute(select(JobRecord.cancel_requested, JobRecord.worker, JobRecord.state)
                     .where(JobRecord.id == job_id)).one_or_none()
    return row is not None and not row.cancel_requested and row.worker == worker and row.state == "running"


def finish(db: Session, job_id: int, worker: str, **fields) -> bool:
    """End the job as ``fields`` say, if ``worker`` still has it."""
    result = db.execute(update(JobRecord).where(JobRecord.id == job_id, JobRecord.worker == worker,
                                                JobRecord.state == "running")
                        .values(finished_at=utcnow(), **fields).execution_options(synchronize_session=False))
    return result.rowcount == 1


def _give_up(job: JobRecord, now) -> None:
    job.state, job.finished_at = "failed", now
    job.error = f"its runner stopped {job.attempts} times (the process was killed or lost)"


def requeue_stale(db: Session, older_than_s: float, max_attempts: int) -> None:
    """Running jobs whose runner has not been heard of for ``older_than_s`` (it died: killed, or lost) go
    back to the queue, or fail once tried ``max_attempts`` times."""
    now = utcnow()
    cutoff = now - timedelta(seconds=older_than_s)
    for job in db.scalars(select(JobRecord).where(JobRecord.state == "running", JobRecord.heartbeat_at < cutoff)):
        if job.attempts < max_attempts:
            job.state, job.worker, job.progress = "queued", None, 0.0
        else:
            _give_up(job, now)


def take(db: Session, job_id: int, worker: str, max_attempts: int) -> JobRecord | None:
    """Job ``job_id`` for ``worker``, as the task queue handed it over (also one whose runner died: its
    attempts count up); None if it has ended, or failed now for having been tried ``max_attempts`` times."""
    job = db.get(JobRecord, job_id, with_for_update=True) if storable(job_id) else None
    if job is None or job.state not in ACTIVE:
        return None
    now = utcnow()
    if job.attempts >= max_attempts:
        _give_up(job, now)
        return None
    job.state, job.worker, job.attempts, job.started_at, job.heartbeat_at = "running", worker, job.attempts + 1, now, now
    return job
