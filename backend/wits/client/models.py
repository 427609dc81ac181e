"""The client's results: the server's own pydantic models, and two numpy views of its answers.

Plans, hazards, terrains, rovers, accounts, events, detections, proposals and the write
answers are the API's models (:mod:`wits.plans.schema`, :mod:`wits.plans.payloads`,
:mod:`wits.accounts.schema`, ...), re-exported here under the names scripts use. Two
answers are given numpy form: the simulation (validated against the API's
:class:`~wits.plans.simulation.Simulation`, then its columns as arrays, shaped like
:class:`wits.SimulationResult`) and a height grid (binary, not JSON).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydantic import ValidationError

from ..accounts.schema import Token, User
from ..detect.suggest import Suggestion
from ..errors import ServerError
from ..plans.detection import DetectOut as Detection
from ..plans.payloads import HazardWrite, Member, PlanEvent as Event, Waypoints
from ..plans.columnar import KINDS, read_arrow
from ..plans.repair import Proposal
from ..plans.schema import Hazard, Plan
from ..plans.simulation import Simulation as SimulationPayload
from ..terrain.grid import Terrain
from ..traverse.hazards import Hazard as HazardZone
from ..traverse.result import Columns

# The server's own models, under the names scripts know (one class each for the API and the client).
__all__ = ["Detection", "Event", "HazardWrite", "HeightGrid", "Member", "PlanState", "Proposal", "Simulation", "Suggestion",
           "Token", "User", "Waypoints", "column"]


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
        """Parse the docs/design.md §8 simulation JSON, checked against the API's model (its columns by :func:`column`).

        Examples
        --------
        >>> sim = Simulation.from_json({"samples": {"s": [0.0, 0.5], "hazard_class": ["safe", "risky"]},
        ...     "segments": [{"start_s": 0.0, "end_s": 0.25, "class": "safe"},
        ...                  {"start_s": 0.25, "end_s": 0.5, "class": "risky"}],
        ...     "violations": [], "summary": None, "hazards": [], "turns": []})
        >>> sim.samples.s.tolist(), sim.segments[1], len(sim.samples)
        ([0.0, 0.5], (0.25, 0.5, 'risky'), 2)
        """
        samples = Columns({k: column(k, v) for k, v in (body.get("samples") or {}).items()})
        return cls._with_samples(body, samples)

    @classmethod
    def from_arrow(cls, data: bytes) -> Simulation:
        """Parse the Arrow stream form of the simulation (``Accept: application/vnd.apache.arrow.stream``):
        the same columns as :meth:`from_json` gives, without parsing 10^6 numbers of text."""
        document, path, table = _arrow(data)
        return cls._with_samples(document, arrow_columns(table) if path else Columns())

    @classmethod
    def _with_samples(cls, body: dict[str, Any], samples: Columns) -> Simulation:
        # The columns are checked as they become arrays; the model checks the rest (no 10^6 floats through it).
        try:
            SimulationPayload.model_validate({**body, "samples": None})
        except ValidationError as exc:
            raise ServerError(f"the answer is not the API's simulation: {exc.errors()[0]['msg']}") from None
        return cls(samples=samples,
                   segments=[(float(g["start_s"]), float(g["end_s"]), g["class"]) for g in body.get("segments", [])],
                   violations=list(body.get("violations", [])), summary=body.get("summary"),
                   hazards=[HazardZone(**h) for h in body.get("hazards", [])], turns=list(body.get("turns", [])),
                   revision=body.get("revision"), message=body.get("message"))


def _arrow(data: bytes):
    try:
        return read_arrow(data)
    except Exception as exc:  # noqa: BLE001 - whatever pyarrow finds wrong, the answer is not ours
        raise ServerError(f"the answer is not the API's Arrow stream: {exc}") from None


def arrow_columns(table) -> Columns:
    """An Arrow table of sample columns as numpy arrays, exactly as :func:`column` makes them of the JSON:
    null in floats NaN (+inf in ``margin_m``), integers int64, classes strings, ``wheel_z`` n×6."""
    import pyarrow as pa

    out = Columns()
    for name in table.column_names:
        values = table.column(name).combine_chunks()
        kind = KINDS.get(name, "float")
        if kind == "class":
            out[name] = np.array(values.cast(pa.string()).to_pylist(), dtype=str)
        elif kind == "int":
            out[name] = values.to_numpy(zero_copy_only=False).astype(np.int64)
        elif kind == "wheels":
            out[name] = values.flatten().to_numpy(zero_copy_only=False).astype(float).reshape(-1, 6)
        else:
            out[name] = values.to_numpy(zero_copy_only=False).astype(float)
            if name == "margin_m":
                out[name][np.isnan(out[name])] = np.inf
    return out


@dataclass(frozen=True, eq=False)
class PlanState:
    """A plan opened in one request (``GET /api/plans/{id}/state``): the plan, its hazards, its waypoints
    and its simulation, all at ``revision`` (base your next write on it). ``event_id`` is the event
    that made that revision: ``client.events(plan.id, after=state.event_id)`` then misses no change.

    Examples
    --------
    >>> state = client.plan_state(plan.id)                          # doctest: +SKIP
    >>> state.revision == state.plan.revision == state.simulation.revision  # doctest: +SKIP
    True
    """

    revision: int
    plan: Plan
    hazards: list[Hazard]
    waypoints: Waypoints
    simulation: Simulation
    event_id: int = 0

    @classmethod
    def from_json(cls, body: dict[str, Any]) -> PlanState:
        return cls._parse(body, Simulation.from_json(body.get("simulation") or {}))

    @classmethod
    def from_arrow(cls, data: bytes) -> PlanState:
        """Parse the Arrow stream form of a plan state (its simulation's columns in the record batch)."""
        document, path, table = _arrow(data)
        simulation = document.get("simulation") or {}
        return cls._parse(document, Simulation._with_samples(simulation, arrow_columns(table) if path else Columns()))

    @classmethod
    def _parse(cls, body: dict[str, Any], simulation: Simulation) -> PlanState:
        try:
            plan = Plan.model_validate(body["plan"])
            hazards = [Hazard.model_validate(h) for h in body["hazards"]]
            waypoints = Waypoints(waypoints=body["waypoints"], revision=body["revision"],
                                  version=plan.waypoints_version)
        except (KeyError, TypeError, ValidationError) as exc:
            raise ServerError(f"the answer is not the API's plan state: {exc}") from None
        return cls(revision=int(body["revision"]), plan=plan, hazards=hazards, waypoints=waypoints,
                   simulation=simulation, event_id=int(body.get("event_id") or 0))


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
