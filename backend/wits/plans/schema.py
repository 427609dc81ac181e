"""Pydantic models of the plan resources (docs/design.md §8); the generated JSON Schemas come from these."""
from __future__ import annotations

from datetime import datetime
from typing import Literal

from pydantic import BaseModel, Field

from ..rover.geometry import RoverGeometry
from ..traverse.settings import JsonInt, PlanSettings, StrictIn as _In, Waypoint
from ..validation import NO_NUL
from .status_schema import StatusFields


class PlanCreate(_In):
    name: str = Field(min_length=1, max_length=200, pattern=NO_NUL)
    terrain_id: JsonInt
    rover: str | RoverGeometry = "m2020"
    settings: PlanSettings = Field(default_factory=PlanSettings)
    revision: JsonInt | None = None


class PlanUpdate(_In):
    name: str | None = Field(None, min_length=1, max_length=200, pattern=NO_NUL)
    rover: str | RoverGeometry | None = None
    settings: PlanSettings | None = None
    revision: JsonInt | None = None


class Plan(StatusFields):
    """A plan, with its status (draft, approved, sent, executed: docs/approval.md)."""

    id: int
    name: str
    terrain_id: int
    rover: str | RoverGeometry
    settings: PlanSettings
    revision: int = Field(description="the plan's revision: every change to it raises this by one")
    version: int = Field(description='the revision that last changed the name or rover (If-Match: "v<version>" '
                                        "to change them)")
    settings_version: int = Field(description="the revision that last changed the settings")
    waypoints_version: int = Field(description="the revision that last changed the waypoints")
    created_at: datetime
    updated_at: datetime


class HazardIn(_In):
    x: float = Field(ge=-1e9, le=1e9)
    y: float = Field(ge=-1e9, le=1e9)
    z: float | None = Field(None, ge=-1e9, le=1e9)
    radius: float = Field(gt=0, le=1e6)
    comment: str = Field("", max_length=2000, pattern=NO_NUL)
    source: Literal["manual", "auto"] = "manual"
    revision: JsonInt | None = None


class Hazard(BaseModel):
    id: int
    x: float
    y: float
    z: float | None
    radius: float
    comment: str
    source: str
    author: str
    version: int = Field(description='the plan revision that last changed it (If-Match: "v<version>" to '
                                        "change or delete it)")
    created_at: datetime
    updated_at: datetime


class WaypointsIn(_In):
    waypoints: list[Waypoint] = Field(max_length=10_000)
    revision: JsonInt | None = None


class Change(BaseModel):
    """What setting the waypoints answers: the waypoints written and the plan's new revision."""

    revision: int = Field(description="the plan's new revision, also the waypoints' new version")
    plan_id: int
    waypoints: list[Waypoint]


class SimulateIn(PlanSettings):
    """The stateless ``POST /api/simulate``: the same inputs as ``wits.simulate``.

    The settings (step, distances, mode) are a :class:`PlanSettings`, with its checks.
    """

    terrain_id: JsonInt
    rover: str | RoverGeometry = "m2020"
    waypoints: list[Waypoint] = Field(min_length=2, max_length=10_000)
    hazards: list[HazardIn] = Field(default_factory=list, max_length=100_000)


class ImportResult(BaseModel):
    """What a hazards or waypoints import answers: the plan's new revision, how many were imported, and
    what was written: the hazards added (a hazards import) or the plan's new waypoints (a waypoints
    import); the other list is empty."""

    revision: int
    plan_id: int
    count: int
    hazards: list[Hazard] = Field(default_factory=list)
    waypoints: list[Waypoint] = Field(default_factory=list)
