"""A plan's status and the rules that move it (docs/approval.md).

``draft`` → ``approved`` (a planner approves the revision they reviewed, which must be the current
one) → ``sent`` (that revision sent to the rover as a ``drive`` job: jobs/drives.py) → ``executed``
(a drive's telemetry stored for the revision sent). Any edit makes the plan a draft again: an
approval is of one revision, and the edit made another. Withdrawing an approval makes it a draft.

Each change is one conditional UPDATE (storage/plans.py ``set_status``), so of two racing changes
one finds the plan no longer as it expected and is refused (409); each is logged as a
``plan_status`` event at the revision it concerns, so the history lists it and the plan's event
socket tells everyone. A status change is no edit: the revision stays. Routes call these; the
caller commits.
"""
from __future__ import annotations

from ..errors import ConflictError, StatusConflict
from ..storage import plans as store
from ..storage.models import utcnow
from .presentation import status_fields
from .status_schema import PlanStatus

STATUS_EVENT = store.STATUS_EVENT
NO_APPROVAL = {"approved_revision": None, "approved_by": None, "approved_at": None}


def status_out(plan) -> PlanStatus:
    """The plan's status as the API answers it.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> status_out(SimpleNamespace(id=3, revision=5, status="draft")).model_dump(include={"status", "sendable"})
    {'status': 'draft', 'sendable': False}
    """
    return PlanStatus(plan_id=plan.id, revision=plan.revision, **status_fields(plan))


def _logged(db, plan, change: str, author: str, **extra):
    payload = {"change": change, **extra, "status": status_out(plan).model_dump(mode="json")}
    return store.log_event(db, plan, STATUS_EVENT, payload, author)


def _stale(db, plan, revision: int, verb: str) -> ConflictError:
    """409 ``stale_revision``: the revision named is not the plan's current one; who made that one."""
    made = store.event_at(db, plan.id, plan.revision)
    by = f" ({made.author} changed it)" if made is not None and made.author and plan.revision > revision else ""
    return ConflictError(f"revision {revision} cannot be {verb}: the plan is at revision {plan.revision}{by}; "
                         f"review revision {plan.revision} and name that one", current_revision=plan.revision)


def approve(db, plan, revision: int, user):
    """Approve ``revision`` of a draft plan for ``user`` (a planner on the plan: the route checks).

    Refused with 409 ``stale_revision`` if the plan is no longer at ``revision`` (someone edited it
    after the reviewer saw it), and 409 ``wrong_status`` if it is not a draft (approved already, or
    sent). Returns the ``plan_status`` event.
    """
    values = {"status": "approved", "approved_revision": revision, "approved_by": user.username,
              "approved_at": utcnow()}
    if not store.set_status(db, plan, values, revision=revision, status=("draft",)):
        if plan.revision != revision:
            raise _stale(db, plan, revision, "approved")
        raise StatusConflict(f"plan {plan.id} is {_described(plan)}: only a draft can be approved",
                             current_revision=plan.revision, plan_status=plan.status)
    return _logged(db, plan, "approved", user.username)


def withdraw(db, plan, user):
    """Withdraw the approval of an approved (not yet sent) plan: it is a draft again. 409 ``wrong_status``
    if it is not approved (a sent plan's drive is a job: cancel that). Returns the event."""
    was = plan.approved_revision
    if not store.set_status(db, plan, {"status": "draft", **NO_APPROVAL}, status=("approved",)):
        raise StatusConflict(f"plan {plan.id} is {_described(plan)}: only an approved plan's approval can be "
                             "withdrawn", current_revision=plan.revision, plan_status=plan.status)
    return _logged(db, plan, "withdrawn", user.username, approved_revision=was)


def claim_send(db, plan, revision: int) -> None:
    """Mark ``revision`` sent, if it is the approved and current revision (jobs/drives.py then stores the
    drive job and calls :func:`sent`, in the same transaction). 409 ``stale_revision`` if the plan is
    at another revision, ``wrong_status`` if it is not approved (a draft, or sent already: of two
    racing sends one wins)."""
    values = {"status": "sent", "sent_revision": revision, "sent_at": utcnow(), "sent_job_id": None,
              "executed_at": None}
    if not store.set_status(db, plan, values, revision=revision, status=("approved",), approved_revision=revision):
        if plan.revision != revision:
            raise _stale(db, plan, revision, "sent")
        raise StatusConflict(f"plan {plan.id} is {_described(plan)}: only an approved revision can be sent",
                             current_revision=plan.revision, plan_status=plan.status)


def sent(db, plan, job_id: int, author: str):
    """Record the drive job of the send :func:`claim_send` made; returns the event."""
    plan.sent_job_id = job_id
    db.flush()
    return _logged(db, plan, "sent", author, job_id=job_id)


def after_edit(db, plan, author: str = ""):
    """An edit made a new revision (plans/basis.py ``advance``, which holds the plan's row): a plan that
    was approved, sent or executed is a draft again, and the history says so. Returns the event, or
    None for a plan that was a draft."""
    if plan.status == "draft":
        return None
    was, approved = plan.status, plan.approved_revision
    store.set_status(db, plan, {"status": "draft", **NO_APPROVAL})
    return _logged(db, plan, "edited", author, was=was, approved_revision=approved)


def mark_executed(db, plan_id: int, revision: int, author: str = ""):
    """A drive's telemetry was stored for ``revision`` of plan ``plan_id``: if that is the revision sent,
    the plan is executed (``executed_at`` now; its status ``executed`` if it is still ``sent``: an edit
    since made it a draft, which it stays). Telemetry of a revision that was not sent changes nothing.

    Call it in the transaction that stores the drive. Returns the ``plan_status`` event (hand it to
    ``notify.after_commit`` in a route), or None when nothing changed.

    Examples
    --------
    >>> mark_executed(db, plan.id, plan.sent_revision, author="cora")   # doctest: +SKIP
    <PlanEvent ...>
    """
    plan = store.get_plan(db, plan_id)
    now = utcnow()
    if not store.set_status(db, plan, {"status": "executed", "executed_at": now}, sent_revision=revision,
                            status=("sent", "executed")):
        if not store.set_status(db, plan, {"executed_at": now}, sent_revision=revision):
            return None
    return _logged(db, plan, "executed", author, revision=revision)


def _described(plan) -> str:
    """The plan's status in words, for a refusal.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> _described(SimpleNamespace(status="approved", approved_revision=4, approved_by="alice", sent_revision=None))
    'approved (revision 4 by alice)'
    """
    if plan.status == "approved":
        return f"approved (revision {plan.approved_revision} by {plan.approved_by})"
    if plan.status in ("sent", "executed"):
        return f"{plan.status} (revision {plan.sent_revision})"
    return plan.status
