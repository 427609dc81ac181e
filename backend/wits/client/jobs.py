"""Client methods for jobs: long work in the background (docs/design.md §8.7)."""
from __future__ import annotations

import time

from ..errors import ConnectionFailed, WitsError
from ..jobs.schema import JobOut
from .http import Transport

ENDED = ("done", "failed", "cancelled")


class JobFailed(WitsError):
    """A job ended failed (``.job`` holds it; ``.message`` says why)."""

    code = "job_failed"

    def __init__(self, job: JobOut):
        super().__init__(job.error or f"job {job.id} {job.state}", field="job_id")
        self.job = job


class JobMethods:
    _t: Transport

    def start_job(self, kind: str, **params) -> JobOut:
        """Start a job (``kind="synthetic_terrain", size_m=1500, cell_size=0.25, name=...``); returns it queued."""
        return JobOut.model_validate(self._t.json("POST", "/api/jobs", json={"kind": kind, **params}))

    def job(self, job_id: int) -> JobOut:
        return JobOut.model_validate(self._t.json("GET", f"/api/jobs/{int(job_id)}"))

    def jobs(self) -> list[JobOut]:
        """Your jobs, newest first."""
        return [JobOut.model_validate(j) for j in self._t.json("GET", "/api/jobs")]

    def cancel_job(self, job_id: int) -> JobOut:
        """Cancel: a queued job ends at once, a running one at its next step."""
        return JobOut.model_validate(self._t.json("DELETE", f"/api/jobs/{int(job_id)}"))

    def wait_job(self, job_id: int, timeout: float | None = None, poll_s: float = 0.5, on_progress=None) -> JobOut:
        """The job once it has ended; :class:`JobFailed` if it failed or was cancelled, ConnectionFailed
        after ``timeout`` seconds. ``on_progress(job)`` is called at each poll.

        Examples
        --------
        >>> job = client.start_job("synthetic_terrain", size_m=1500, cell_size=0.25)   # doctest: +SKIP
        >>> terrain = client.terrain(client.wait_job(job.id).result["terrain_id"])  # doctest: +SKIP
        """
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            job = self.job(job_id)
            if on_progress is not None:
                on_progress(job)
            if job.state in ENDED:
                if job.state != "done":
                    raise JobFailed(job)
                return job
            if deadline is not None and time.monotonic() > deadline:
                raise ConnectionFailed(f"job {job_id} still {job.state} after {timeout:g} s", field="timeout")
            time.sleep(poll_s)
