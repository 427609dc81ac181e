"""Running jobs (jobs/queue.py): one runner thread per process, one job at a time, recording progress,
a heartbeat and the outcome in the jobs table.

On PostgreSQL the runner is a consumer of the task queue (storage/job_queue.py, pgqueuer): woken by
NOTIFY, taking jobs with SKIP LOCKED; a job whose worker stops beating (SIGKILLed) is picked again
after ``stale_s``. On SQLite, runners take the oldest queued job with one conditional UPDATE and give
a dead runner's job back after ``stale_s``. Either way a job is run at most ``MAX_ATTEMPTS`` times,
then failed: never left "running" for ever. A cancel sets ``cancel_requested``; the job stops at its
next progress step, as does a job that has run longer than ``WITS_JOB_MAX_S`` (it fails, saying so).
"""
from __future__ import annotations

import asyncio
import logging
import os
import threading
import time

from ..errors import WitsError
from ..storage import job_queue
from ..storage import jobs as store
from .queue import job_out
from ..terrains.preparation import clean_error

log = logging.getLogger("wits.jobs")
MAX_ATTEMPTS = 2
BEAT_S = 1.0
CANCEL_CHECK_S = 0.25  # between beats a cancel is looked for this often (a read), so it lands in well under 1 s


def job_max_s() -> float:
    """How long one job may run (``WITS_JOB_MAX_S``, default 7200 s): longer, it is stopped and failed."""
    return max(1.0, float(os.environ.get("WITS_JOB_MAX_S", "7200")))


class Stopped(Exception):
    """The job was cancelled, or taken from this runner: stop working on it."""


class JobContext:
    """What a job's work gets: ``progress(fraction)`` (raises :class:`Stopped` once it should stop)."""

    def __init__(self, runner: "JobRunner", job_id: int, user_id: int | None):
        self.runner, self.job_id, self.user_id = runner, job_id, user_id  # runner.plans: a PlanRunner
        self.fraction = 0.0
        self.told = 0.0  # the progress last told to the plan's sockets
        self.stop = threading.Event()
        self.started = time.monotonic()
        self.over_time = False

    @property
    def sessions(self):
        return self.runner.sessions

    @property
    def data_dir(self):
        return self.runner.data_dir

    def progress(self, fraction: float) -> None:
        self.fraction = max(self.fraction, min(1.0, float(fraction)))
        if self.stop.is_set():
            raise Stopped()


class JobRunner:
    """The process's job runner: ``kick()`` after a commit that queued a job; ``start()`` / ``stop()``."""

    def __init__(self, sessions, data_dir, kinds: dict, stale_s: float | None = None, database_url: str = "",
                 on_change=None, plans=None):
        self.sessions, self.data_dir, self.kinds = sessions, data_dir, kinds
        self.on_change = on_change  # on_change(plan_id, job JSON): a plan's job started, progressed or ended
        self.queue_url = database_url if database_url.startswith("postgresql") else ""  # pgqueuer's database
        from ..plans.running import PlanRunner

        # The terrain and result caches of plan jobs (detect, repair): a server's own, so that a mission
        # terrain is held once per process; a worker makes its own.
        self.plans = plans if plans is not None else PlanRunner(data_dir)
        self.stale_s = stale_s if stale_s is not None else float(os.environ.get("WITS_JOB_STALE_S", "30"))
        self.max_s = job_max_s()
        self.name = f"{os.getpid()}-{os.urandom(3).hex()}"
        self._wake = threading.Event()
        self._stopping = threading.Event()
        self._thread = threading.Thread(target=self._consume if self.queue_url else self._loop, name="wits-jobs",
                                        daemon=True)
        self._loop_of_queue: asyncio.AbstractEventLoop | None = None
        self._stop_queue: asyncio.Event | None = None

    def start(self, always: bool = False) -> "JobRunner":
        """Start taking jobs; in a server, ``WITS_JOB_RUNNER=0`` leaves its runner off (``wits worker``
        processes take the jobs; ``always``: this is one)."""
        if always or os.environ.get("WITS_JOB_RUNNER", "1") != "0":
            self._thread.start()
        return self

    @property
    def alive(self) -> bool:
        return self._thread.is_alive()

    def kick(self) -> None:
        self._wake.set()

    def stop(self) -> None:
        self._stopping.set()
        self._wake.set()
        if self._loop_of_queue is not None and self._stop_queue is not None:
            self._loop_of_queue.call_soon_threadsafe(self._stop_queue.set)
        if self._thread.is_alive():
            self._thread.join(5)

    def _loop(self) -> None:
        while not self._stopping.is_set():
            try:
                self._recover()
                while not self._stopping.is_set() and self._run_next():
                    pass
            except Exception:  # noqa: BLE001 - the database away for a moment: try again later
                log.warning("job runner: cannot reach the database", exc_info=True)
            self._wake.wait(min(2.0, self.stale_s / 3))
            self._wake.clear()

    def _consume(self) -> None:
        """PostgreSQL: take jobs from the task queue until stopped (reconnecting after a lost database)."""
        async def main():
            self._loop_of_queue, self._stop_queue = asyncio.get_running_loop(), asyncio.Event()
            while not self._stopping.is_set():
                try:
                    await job_queue.consume(self.queue_url, self._run_taken, self.stale_s, self._stop_queue)
                except Exception:  # noqa: BLE001 - the database away: try again
                    log.warning("job queue: consumer stopped; reconnecting", exc_info=True)
                    await asyncio.sleep(1.0)

        asyncio.run(main())

    def _run_taken(self, job_id: int) -> None:
        with self.sessions.begin() as db:
            job = store.take(db, job_id, self.name, MAX_ATTEMPTS)
            if job is None:
                return
            kind, params, user_id = job.kind, dict(job.params), job.user_id
        self._execute(job_id, kind, params, user_id)

    def _recover(self) -> None:
        """Jobs of runners not heard of for ``stale_s``: back to the queue, or failed after MAX_ATTEMPTS."""
        with self.sessions.begin() as db:
            store.requeue_stale(db, self.stale_s, MAX_ATTEMPTS)

    def _run_next(self) -> bool:
        with self.sessions.begin() as db:
            job_id = store.claim_next(db, self.name)
            if job_id is None:
                return False
            job = store.get_job(db, job_id)
            kind, params, user_id = job.kind, dict(job.params), job.user_id
        self._execute(job_id, kind, params, user_id)
        return True

    def _execute(self, job_id: int, kind: str, params: dict, user_id: int | None) -> None:
        ctx = JobContext(self, job_id, user_id)
        self._tell(job_id)  # running
        beating = threading.Thread(target=self._beat, args=(ctx,), name=f"wits-job-{job_id}", daemon=True)
        beating.start()
        try:
            result = self.kinds[kind](ctx, params)
            outcome = {"state": "done", "progress": 1.0, "result": result}
        except Stopped:
            outcome = {"state": "cancelled"} if not ctx.over_time else {
                "state": "failed", "error": f"stopped after {self.max_s:g} s, the longest a job may run "
                                            "(WITS_JOB_MAX_S): ask for less at once"}
        except WitsError as exc:
            outcome = {"state": "failed", "error": clean_error(str(exc), self.data_dir)}
        except Exception as exc:  # noqa: BLE001 - a job's failure is its outcome, never the runner's end
            log.exception("job %s failed", job_id)
            outcome = {"state": "failed", "error": f"internal error ({type(exc).__name__}); it has been logged"}
        finally:
            ctx.stop.set()
            beating.join(5)
        with self.sessions.begin() as db:
            store.finish(db, job_id, self.name, **outcome)
        self._tell(job_id)

    def _tell(self, job_id: int) -> None:
        """A plan's job changed: say so to the plan's live sockets (``on_change``: api/presence.py)."""
        if self.on_change is None:
            return
        try:
            with self.sessions() as db:
                job = store.get_job(db, job_id)
                if job.plan_id is not None:
                    self.on_change(job.plan_id, job_out(job).model_dump(mode="json"))
        except Exception:  # noqa: BLE001 - progress shown late is no failure of the job
            log.warning("job %s: progress not told", job_id, exc_info=True)

    def _beat(self, ctx: JobContext) -> None:
        """While the job runs: a heartbeat every BEAT_S, and its progress within CANCEL_CHECK_S of moving (a
        job's work of a second or two shows it moving); a cancel request stops it (looked for every
        CANCEL_CHECK_S, so that it lands at the job's next step)."""
        last_beat = time.monotonic()
        while not ctx.stop.wait(CANCEL_CHECK_S):
            if time.monotonic() - ctx.started > self.max_s:
                ctx.over_time = True
                ctx.stop.set()
                return
            if time.monotonic() - last_beat < BEAT_S and ctx.fraction == ctx.told:
                try:
                    with self.sessions() as db:
                        if not store.still_wanted(db, ctx.job_id, self.name):
                            ctx.stop.set()
                except Exception:  # noqa: BLE001 - the next beat looks again
                    log.warning("job %s: cancel check failed", ctx.job_id, exc_info=True)
                continue
            last_beat = time.monotonic()
            try:
                with self.sessions.begin() as db:
                    if not store.beat(db, ctx.job_id, self.name, ctx.fraction):
                        ctx.stop.set()  # cancelled, or given to another runner
                if ctx.fraction != ctx.told:
                    ctx.told = ctx.fraction
                    self._tell(ctx.job_id)
            except Exception:  # noqa: BLE001 - one missed beat is not fatal; stale_s allows for several
                log.warning("job %s: heartbeat failed", ctx.job_id, exc_info=True)
