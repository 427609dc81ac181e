"""What plan writes answer, the waypoints and members reads, and the live plan events (docs/design.md §8).

The API answers these and :class:`wits.Client` returns them (one class for both). The write
answers unpack like the ``(thing, revision)`` pairs scripts use: ``hazard, rev = c.add_hazard(...)``.
"""
from __future__ import annotations

from datetime import datetime
from typing import Literal

import numpy as np
from pydantic import BaseModel, Field, field_serializer

from ..traverse.settings import Waypoint
from .schema import Hazard

EventKind = Literal["plan_created", "plan_updated", "hazard_added", "hazard_updated", "hazard_deleted",
                    "hazards_imported", "waypoints_set", "plan_restored", "plan_status",
                    "drive_added", "drive_deleted"]


class HazardWrite(BaseModel):
    """What adding or changing a hazard answers: the hazard, and the plan's new revision.

    Examples
    --------
    >>> from datetime import datetime, timezone
    >>> now = datetime(2026, 1, 1, tzinfo=timezone.utc)
    >>> h = Hazard(id=1, x=1, y=2, z=None, radius=1, comment="", source="manual", author="a", version=7,
    ...            created_at=now, updated_at=now)
    >>> hazard, revision = HazardWrite(hazard=h, revision=7)
    >>> hazard.id, revision
    (1, 7)
    """

    hazard: Hazard
    revision: int

    def __iter__(self):  # unpacks as (hazard, revision), like the pair it replaces
        yield self.hazard
        yield self.revision


class Deleted(BaseModel):
    """What deleting a hazard answers: its id, and the plan's new revision."""

    deleted: int
    revision: int


class PlanDeleted(BaseModel):
    """What deleting a plan answers: its id (the plan and its revisions are gone)."""

    deleted: int


class Waypoints(BaseModel):
    """A plan's waypoints and the revision they belong to (base your next write on it).

    Examples
    --------
    >>> wp = Waypoints(waypoints=[Waypoint(x=1, y=2), Waypoint(x=3, y=4)], revision=5, version=5)
    >>> wp.array().tolist(), list(wp)[1]
    ([[1.0, 2.0], [3.0, 4.0]], 5)
    """

    waypoints: list[Waypoint]
    revision: int
    version: int = Field(description='the revision that last changed them (If-Match: "v<version>" to replace them)')

    def __iter__(self):  # unpacks as (waypoints, revision)
        yield self.waypoints
        yield self.revision

    @classmethod
    def from_json(cls, body: dict) -> Waypoints:
        return cls.model_validate(body)

    def array(self):
        """The waypoints as an (n, 2) float array of (x, y)."""
        return np.array([(w.x, w.y) for w in self.waypoints], dtype=float).reshape(-1, 2)


class Member(BaseModel):
    """A role granted to a user on one plan, on top of their global role."""

    username: str
    role: Literal["viewer", "scientist", "planner"]


class MemberRemoved(BaseModel):
    removed: str = Field(description="the user name whose role on the plan was removed")


class PlanEvent(BaseModel):
    """One change to a plan, as the live stream (``WS /api/plans/{id}/events``) sends it."""

    event_id: int
    plan_id: int
    revision: int = Field(description="the plan's revision after the change")
    kind: EventKind
    payload: dict = Field(description="what changed: the hazard, the waypoints, the plan's changed fields, ...")
    author: str | None
    created_at: datetime

    @field_serializer("created_at")
    def _iso(self, value: datetime) -> str:
        return value.isoformat()  # the stream's format since its first version (+00:00, not Z)

    @classmethod
    def of(cls, record) -> PlanEvent:
        """The event of a stored ``plan_events`` row."""
        return cls(event_id=record.id, plan_id=record.plan_id, revision=record.revision, kind=record.kind,
                   payload=record.payload, author=record.author, created_at=record.created_at)
