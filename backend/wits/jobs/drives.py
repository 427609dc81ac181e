"""Sending an approved plan to the rover: the ``drive`` job (docs/approval.md).

Here, not in plans/, because plans never know how work is queued (.importlinter): the status rules
are plans/status.py, and this is where they meet the job queue, in one transaction: the plan marked
sent (a conditional UPDATE, so of two racing sends one wins), the job stored and queued, the send
logged. A refused send stores no job.
"""
from __future__ import annotations

from ..plans import status
from .queue import job_out, submit
from .schema import DriveJob, DriveSent


def send(db, plan, revision: int, user):
    """Send ``revision`` of ``plan`` (approved, and the plan's current revision) for ``user``, a planner
    on the plan (the route checks). Returns the :class:`DriveSent` answer and the ``plan_status`` event.

    Refused with 409 ``stale_revision`` (not the current revision), 409 ``wrong_status`` (not approved,
    or sent already), 429 (the user's jobs are at their limit: ``WITS_JOBS_PER_USER``).

    Examples
    --------
    >>> answer, event = send(db, plan, 12, user)          # doctest: +SKIP
    >>> answer.status.status, answer.job.kind, answer.job.params   # doctest: +SKIP
    ('sent', 'drive', {'plan_id': 3, 'revision': 12})
    """
    status.claim_send(db, plan, revision)  # first: it locks the plan row, and refuses a stale or unapproved send
    record = submit(db, DriveJob(kind="drive", plan_id=plan.id, revision=revision), user)
    # The job's plan is its plan_id column too; the params name both, as the drive's body reads them.
    record.params = {"plan_id": plan.id, "revision": revision}
    db.flush()
    event = status.sent(db, plan, record.id, user.username)
    return DriveSent(status=status.status_out(plan), job=job_out(record)), event
