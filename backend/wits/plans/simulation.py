"""The simulation payload (docs/design.md §8): its pydantic models and the result as JSON column arrays.

One model per part, used by the API (response schema), by :class:`wits.Client` (it validates
the answer against them) and, generated, by the TypeScript. The server does not build the
models for an answer: ~10^5 samples × 20 columns would cost more to validate than to simulate,
so :func:`to_parts` and :func:`to_document` shape the result and the models describe it (tests check
that they agree).
"""
from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from ..traverse.hazards import Hazard
from ..traverse.result import SimulationResult

HazardClass = Literal["safe", "risky", "collision"]
PoseFlagName = Literal["off_terrain", "unreachable", "tilt", "rocker", "bogie", "clearance", "wheel_step"]
Column = list[float | None]  # null: no value there (no pose; for margin_m: no hazard at all, +inf)


class _Out(BaseModel):
    # The wire names are the contract; a Python keyword ("class") travels under its alias.
    model_config = ConfigDict(populate_by_name=True, serialize_by_alias=True)


class SimulationSamples(_Out):
    """One column per quantity, one value per path sample (docs/design.md §7 ``result.samples``)."""

    s: list[float] = Field(description="distance along the path [m]")
    x: list[float] = Field(description="easting of the body origin, world frame [m]")
    y: list[float] = Field(description="northing of the body origin, world frame [m]")
    heading_deg: list[float] = Field(description="direction of travel, clockwise from north [°]")
    z: Column = Field(description="height of the body origin (the mean of the rocker pivots) [m]; null: no pose")
    ground_z: Column = Field(description="terrain height under the body origin (x, y) [m]; null off the terrain")
    pitch_deg: Column = Field(description="body pitch, nose up positive [°]")
    roll_deg: Column = Field(description="body roll, right side down positive [°]")
    tilt_deg: Column = Field(description="angle between the body's up axis and the vertical [°]")
    rocker_left_deg: Column = Field(description="left rocker angle to the body, forward end up positive [°]")
    rocker_right_deg: Column = Field(description="right rocker angle to the body (= −rocker_left) [°]")
    bogie_left_deg: Column = Field(description="left bogie angle to its rocker, forward end up positive [°]")
    bogie_right_deg: Column = Field(description="right bogie angle to its rocker, forward end up positive [°]")
    clearance_m: Column = Field(description="lowest belly point above the highest terrain under it [m]")
    wheel_step_m: Column = Field(description="largest terrain height change under a wheel [m]")
    wheel_z: list[Column] = Field(description="axle heights [m], 6 per sample in docs/design.md §3 wheel order")
    flags: list[int] = Field(description="pose flag bits (wits.rover.flags.PoseFlag)")
    margin_m: Column = Field(description="distance to the nearest hazard zone [m]; null with no hazard at all")
    hazard_class: list[HazardClass]
    nearest_hazard: list[int] = Field(description="index into hazards of the nearest zone (-1: none)")
    leg: list[int] = Field(description="index of the leg (waypoint to waypoint) the sample lies on")


class Segment(_Out):
    """A span of the path with one class."""

    start_s: float
    end_s: float
    class_: HazardClass = Field(alias="class")


class Violation(_Out):
    """A span of the path where one pose flag is raised."""

    start_s: float
    end_s: float
    flag: PoseFlagName


class FlagCounts(_Out):
    """Samples raising each pose flag."""

    off_terrain: int
    unreachable: int
    tilt: int
    rocker: int
    bogie: int
    clearance: int
    wheel_step: int


class TurnCounts(_Out):
    count: int
    risky: int
    collision: int
    violations: int = Field(description="turns raising a pose flag")


class SimulationSummary(_Out):
    """The totals of a simulation."""

    length_m: float
    safe_m: float
    risky_m: float
    collision_m: float
    samples: int
    violations: int = Field(description="samples with a pose-limit violation or no pose")
    flag_counts: FlagCounts
    worst_class: HazardClass = Field(description="the worst class anywhere, turns in place included")
    turns: TurnCounts
    mode: Literal["small_angle", "exact"] = Field(description="the pose solver that produced these poses")


class Turn(_Out):
    """A turn in place at a waypoint: the swept footprint's class and the pose flags of the sweep."""

    waypoint: int
    s: float
    x: float
    y: float
    from_heading_deg: float
    to_heading_deg: float
    angle_deg: float
    margin_m: float | None = Field(description="null with no hazard at all")
    class_: HazardClass = Field(alias="class")
    nearest_hazard: int
    flags: list[PoseFlagName]


class SimulatedHazard(Hazard):
    """A hazard zone as the simulation used it: a :class:`wits.Hazard`, ``z`` the terrain height where none
    was given (null off the terrain)."""

    model_config = ConfigDict(json_schema_serialization_defaults_required=True)  # every field is always sent


class Simulation(_Out):
    """``GET /api/plans/{id}/simulation`` and ``POST /api/simulate``.

    ``revision`` is the plan revision simulated (absent for ``POST /api/simulate``); a plan
    without a route has ``samples`` and ``summary`` null and a ``message`` saying why.
    """

    samples: SimulationSamples | None
    segments: list[Segment]
    violations: list[Violation]
    summary: SimulationSummary | None
    hazards: list[SimulatedHazard]
    turns: list[Turn]
    revision: int | None = None
    message: str | None = Field(None, description="why there is no simulation (then samples is null)")


def to_parts(result: SimulationResult) -> tuple[dict[str, np.ndarray], dict]:
    """A :class:`SimulationResult` as its sample columns (numpy, floats rounded to 6 decimals, NaN and
    infinities kept) and the rest of its :class:`Simulation` document (plain JSON values).

    Both answer forms are made of these: :func:`to_document` (None for NaN and infinities) and the Arrow
    stream (:func:`wits.plans.columnar.columns_to_arrow`, nulls there), so they carry the same values.
    """
    columns = {}
    for name, column in result.samples.items():
        a = np.asarray(column)
        columns[name] = np.round(a, 6) if a.dtype.kind == "f" else a
    rest = {
        "samples": None,
        "segments": [{"start_s": a, "end_s": b, "class": c} for a, b, c in result.segments],
        "violations": result.violations,
        "summary": result.summary,
        "hazards": [h.model_dump() for h in result.hazards],
        "turns": result.turns,
    }
    return columns, rest


def json_columns(columns: dict[str, np.ndarray]) -> dict[str, list]:
    """Sample columns as JSON lists: None where a float is NaN or infinite."""
    return {name: (np.where(np.isfinite(a), a, None) if a.dtype.kind == "f" else a).tolist()
            for name, a in columns.items()}


def to_document(columns: dict[str, np.ndarray] | None, rest: dict) -> dict:
    """The :class:`Simulation`-shaped dict of plain lists of :func:`to_parts`' two halves: None where a
    float is NaN or infinite (no pose, no hazard); no columns at all is ``samples: None``.

    Examples
    --------
    >>> import wits
    >>> t = wits.Terrain.synthetic(seed=1, size_m=20, cell_size=0.2)
    >>> body = to_document(*to_parts(wits.simulate(t, "m2020", [(5, 5), (15, 5)], step=0.5)))
    >>> Simulation.model_validate(body).segments[0].class_, body["samples"]["margin_m"][0]
    ('safe', None)
    """
    return {**rest, "samples": None if columns is None else json_columns(columns)}


def no_route(revision: int) -> dict:
    """The simulation of a plan with fewer than two waypoints: none, and why."""
    return {"revision": revision, "samples": None, "segments": [], "violations": [], "summary": None,
            "hazards": [], "turns": [], "message": "the plan needs at least two waypoints"}
