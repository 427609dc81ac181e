"""A plan's status as the API takes and answers it (docs/approval.md): draft → approved → sent →
executed, the revision approved and by whom, the revision sent and its drive job. The rules are
plans/status.py; no storage here (the Python client shares these models)."""
from __future__ import annotations

from datetime import datetime
from typing import Literal

from pydantic import BaseModel, Field, computed_field

from ..traverse.settings import JsonInt, StrictIn

StatusName = Literal["draft", "approved", "sent", "executed"]
STATUSES: tuple[str, ...] = ("draft", "approved", "sent", "executed")


class StatusFields(BaseModel):
    """What a plan says of its status: part of every :class:`~wits.plans.schema.Plan`.

    The approval fields describe the approval in force (none in a draft); the sent and executed
    fields the plan's last send, kept when an edit makes the plan a draft again.
    """

    status: StatusName = Field("draft", description="draft: being planned; approved: a planner approved "
                               "approved_revision, the current one; sent: sent_revision was sent to the rover as a "
                               "drive job; executed: a drive's telemetry was stored for sent_revision")
    approved_revision: int | None = Field(None, description="the revision approved (while approved, sent or executed)")
    approved_by: str | None = Field(None, description="the planner who approved it (user name)")
    approved_at: datetime | None = None
    sent_revision: int | None = Field(None, description="the revision last sent to the rover")
    sent_at: datetime | None = None
    sent_job_id: int | None = Field(None, description="the drive job of the last send (GET /api/jobs/{id})")
    executed_at: datetime | None = Field(None, description="when a drive's telemetry was stored for sent_revision")


class PlanStatus(StatusFields):
    """``GET /api/plans/{id}/status``: the plan's status and its current revision.

    Examples
    --------
    >>> s = PlanStatus(plan_id=3, revision=12, status="approved", approved_revision=12, approved_by="alice")
    >>> s.status, s.sendable
    ('approved', True)
    """

    plan_id: int
    revision: int = Field(description="the plan's current revision")

    @computed_field(description="whether the current revision may be sent: approved, and the approval is of "
                                "the current revision")
    @property
    def sendable(self) -> bool:
        return self.status == "approved" and self.approved_revision == self.revision


class ApprovalIn(StrictIn):
    """``POST /api/plans/{id}/approval``: approve this revision, which must be the plan's current one."""

    revision: JsonInt = Field(ge=1, description="the revision you approve: the one you reviewed")


class SendIn(StrictIn):
    """``POST /api/plans/{id}/send``: send this revision, which must be the approved and current one."""

    revision: JsonInt = Field(ge=1, description="the approved revision to send")
