"""Typed results of the client that the server's pydantic models (wits.plans.schema) do not cover.

Plans, hazards, terrains and rovers come back as the server's own models
(:class:`~wits.plans.schema.Plan`, ...); here are the rest: the simulation
with numpy column arrays, a height grid, accounts, events, and the
``(thing, revision)`` pairs that writes answer.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime
from typing import Any, NamedTuple

import numpy as np
from pydantic import BaseModel, ConfigDict

from ..plans.schema import Hazard, Waypoint
from ..terrain import Terrain
from ..traverse import Hazard as HazardZone
from ..traverse.simulate import Columns


class User(BaseModel):
    username: str
    role: str


class Token(BaseModel):
    id: int
    name: str
    created_at: datetime
    revoked: bool


class Member(BaseModel):
    username: str
    role: str


class Event(BaseModel):
    """One change to a plan, as the live stream sends it."""

    event_id: int
    plan_id: int
    revision: int
    kind: str
    payload: dict
    author: str | None
    created_at: datetime


class Suggestion(BaseModel):
    """A hazard the terrain suggests (``POST /api/plans/{id}/detect``); stored only when added as a hazard."""

    model_config = ConfigDict(extra="allow")
    x: float
    y: float
    z: float | None
    radius: float
    comment: str
    kind: str
    value: float


class Detection(BaseModel):
    """The suggestions of one detection run, most severe first, and the thresholds it used."""

    model_config = ConfigDict(extra="allow")
    suggestions: list[Suggestion]
    thresholds: dict


class Proposal(BaseModel):
    """A repaired route (``POST /api/plans/{id}/repair``): nothing changes until its waypoints are set.

    ``ok`` with ``waypoints`` whose simulation is all safe; else ``blocked_at`` and a ``message``.
    """

    model_config = ConfigDict(extra="allow")
    ok: bool
    waypoints: list[Waypoint]
    message: str = ""
    length_m: float | None = None
    original_length_m: float | None = None
    summary: dict | None = None
    blocked_at: Waypoint | None = None
    revision: int | None = None  # the plan revision it was made for: base the accepting write on it


class HazardWrite(NamedTuple):
    """What adding or changing a hazard answers: the hazard, and the plan's new revision."""

    hazard: Hazard
    revision: int


class Waypoints(NamedTuple):
    """A plan's waypoints and the revision they belong to (base your next write on it)."""

    waypoints: list[Waypoint]
    revision: int

    @classmethod
    def from_json(cls, body: dict) -> Waypoints:
        return cls([Waypoint.model_validate(w) for w in body["waypoints"]], int(body["revision"]))

    def array(self) -> np.ndarray:
        """The waypoints as an (n, 2) float array of (x, y)."""
        return np.array([(w.x, w.y) for w in self.waypoints], dtype=float).reshape(-1, 2)


def column(name: str, values: list) -> np.ndarray:
    """One JSON column as a numpy array: strings stay strings, integers integers, null in floats NaN.

    The server sends non-finite numbers as null. The only infinite value is
    ``margin_m`` with no hazards at all (+inf), so a null there is +inf.

    Examples
    --------
    >>> column("pitch_deg", [1.5, None]).tolist(), column("flags", [0, 4]).dtype.kind
    ([1.5, nan], 'i')
    >>> column("margin_m", [None, None]).tolist(), column("wheel_z", [[1.0] * 6, [None] * 6]).shape
    ([inf, inf], (2, 6))
    """
    first = next((v for v in np.ravel(np.array(values, dtype=object)) if v is not None), None)
    if isinstance(first, str):
        return np.array(values, dtype=str)
    if isinstance(first, int) and not isinstance(first, bool) and None not in values:
        return np.array(values, dtype=np.int64)
    out = np.array(values, dtype=float)
    if name == "margin_m":
        out[np.isnan(out)] = np.inf
    return out


@dataclass(frozen=True, eq=False)
class Simulation:
    """A simulation from the server, shaped like :class:`wits.SimulationResult`.

    ``samples`` are numpy columns readable as attributes (``sim.samples.pitch_deg``,
    ``wheel_z`` n×6); ``segments`` ``(start_s, end_s, class)`` tuples;
    ``violations`` the pose-flag spans; ``summary`` the totals. ``revision``
    is the plan revision simulated (None for ``POST /api/simulate``);
    ``message`` says why a plan has no simulation yet (then ``samples`` is empty).
    """

    samples: Columns
    segments: list[tuple[float, float, str]]
    violations: list[dict]
    summary: dict | None
    hazards: list[HazardZone] = field(default_factory=list)
    turns: list[dict] = field(default_factory=list)
    revision: int | None = None
    message: str | None = None

    @classmethod
    def from_json(cls, body: dict[str, Any]) -> Simulation:
        """Parse the DESIGN §8 simulation JSON.

        Examples
        --------
        >>> sim = Simulation.from_json({"samples": {"s": [0.0, 0.5], "hazard_class": ["safe", "risky"]},
        ...     "segments": [{"start_s": 0.0, "end_s": 0.25, "class": "safe"},
        ...                  {"start_s": 0.25, "end_s": 0.5, "class": "risky"}],
        ...     "violations": [], "summary": {"length_m": 0.5}, "hazards": []})
        >>> sim.samples.s.tolist(), sim.segments[1], len(sim.samples)
        ([0.0, 0.5], (0.25, 0.5, 'risky'), 2)
        """
        samples = Columns({k: column(k, v) for k, v in (body.get("samples") or {}).items()})
        return cls(samples=samples,
                   segments=[(float(g["start_s"]), float(g["end_s"]), g["class"]) for g in body.get("segments", [])],
                   violations=list(body.get("violations", [])), summary=body.get("summary"),
                   hazards=[HazardZone(**h) for h in body.get("hazards", [])], turns=list(body.get("turns", [])),
                   revision=body.get("revision"), message=body.get("message"))


@dataclass(frozen=True, eq=False)
class HeightGrid:
    """One pyramid level of a stored terrain: heights (row 0 north, NaN = none) and where they lie."""

    z: np.ndarray
    cell_size: tuple[float, float]
    origin: tuple[float, float]
    level: int
    levels: int

    def terrain(self) -> Terrain:
        """This level as a :class:`wits.Terrain`, e.g. to simulate locally on what the server has."""
        return Terrain.from_array(self.z.astype(np.float64), cell_size=self.cell_size, origin=self.origin)
