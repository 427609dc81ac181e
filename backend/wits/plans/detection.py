"""Hazard detection on a plan's terrain for its rover: the API models and the glue (nothing is stored).

Accepting a suggestion is an ordinary ``POST /api/plans/{id}/hazards`` with ``"source": "auto"``.
"""
from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, Field

from ..detect.suggest import Suggestion
from ..detect.thresholds import Thresholds
from ..rovers import resolve
from ..traverse.settings import StrictIn
from ..validation import MAX_COORDINATE
from .inputs import rover_of

# The most severe first; beyond this many a map says more than circles would.
MAX_SUGGESTIONS = 5000

Coordinate = Annotated[float, Field(ge=-MAX_COORDINATE, le=MAX_COORDINATE)]


class DetectIn(StrictIn):
    """Thresholds of ``POST /api/plans/{id}/detect``; each one left out comes from the plan's rover."""

    step_m: float | None = Field(None, gt=0, le=100, description="height range under a wheel-sized square [m]")
    slope_deg: float | None = Field(None, gt=0, lt=90, description="slope of the rover-sized plane fit [°]")
    roughness_m: float | None = Field(None, gt=0, le=100, description="RMS residual of that fit [m]")
    rock_fraction: float | None = Field(None, gt=0, le=10, description="rock height / wheel diameter")
    window_m: float | None = Field(None, gt=0, le=100, description="side of the rover-sized square [m]")
    region: list[Coordinate] | None = Field(None, min_length=4, max_length=4,
                                            description="[x_min, y_min, x_max, y_max] inside the terrain")


HazardSuggestion = Suggestion  # its former name here


class DetectOut(BaseModel):
    """The suggestions of one detection run, most severe first, and the thresholds it used."""

    suggestions: list[Suggestion]
    thresholds: Thresholds = Field(description="the request's, or the rover's defaults")
    cells: int = Field(description="DEM cells examined")
    total: int = Field(description="suggestions found; at most 5000, the most severe, are returned")
    truncated: bool


def detect_for_plan(plan, terrain, data: DetectIn | None, progress=None) -> DetectOut:
    """Suggestions for the plan's terrain and rover, with the thresholds they used."""
    from ..detect.hazards import cell_rect, find_hazards  # the numba kernels: not for reading a DetectOut

    data = data or DetectIn()
    rover = rover_of(plan)
    limits = data.model_dump(exclude={"region"})
    found, total = find_hazards(terrain, rover, region=data.region, limit=MAX_SUGGESTIONS, progress=progress,
                                **limits)
    r0, r1, c0, c1 = cell_rect(terrain, data.region)
    return DetectOut(suggestions=found, thresholds=Thresholds.for_rover(resolve(rover), **limits),
                     cells=(r1 - r0) * (c1 - c0), total=total, truncated=total > MAX_SUGGESTIONS)
