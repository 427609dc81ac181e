"""A stored plan as the engine's inputs: the one place a plan record is unpacked for the engine.

A record (``wits.storage.models.PlanRecord``) keeps its rover as ``{"key": ...}`` or
``{"geometry": {...}}``, its waypoints as ``{"x", "y"}`` dicts and its settings as a dict;
the simulation, the route repair and the hazard detection all read them through here.
No storage import: this works on any object with those attributes.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ..traverse import Hazard
from ..traverse.settings import PlanSettings


def rover_of(record) -> str | dict:
    """The plan's rover as the engine takes it: a preset key or a geometry dict.

    Examples
    --------
    >>> from types import SimpleNamespace as R
    >>> rover_of(R(rover={"key": "m2020"})), rover_of(R(rover={"geometry": {"key": "mine"}}))
    ('m2020', {'key': 'mine'})
    """
    return record.rover.get("key") or record.rover["geometry"]


def engine_hazards(zones) -> list[Hazard]:
    """Hazard zones (stored records, or the ``HazardIn`` of a request) as :class:`wits.Hazard`.

    Examples
    --------
    >>> from types import SimpleNamespace as Z
    >>> engine_hazards([Z(x=1, y=2, z=None, radius=0.5, comment="rock")])[0].radius
    0.5
    """
    return [Hazard(x=h.x, y=h.y, z=h.z, radius=h.radius, comment=h.comment) for h in zones]


@dataclass(frozen=True)
class PlanInputs:
    """What :func:`wits.simulate` and :func:`wits.route.repair_route` take, read from a plan."""

    rover: str | dict
    waypoints: list[tuple[float, float]]
    hazards: list[Hazard] = field(default_factory=list)
    settings: PlanSettings = field(default_factory=PlanSettings)

    def engine_kwargs(self) -> dict:
        """``step, safe_distance, collision_distance, mode`` as keyword arguments of the engine."""
        return self.settings.model_dump()


def inputs_of(record) -> PlanInputs:
    """The engine inputs of a stored plan.

    Examples
    --------
    >>> from types import SimpleNamespace as R
    >>> plan = R(rover={"key": "m2020"}, waypoints=[{"x": 1, "y": 2}, {"x": 3, "y": 4}], hazards=[],
    ...          settings={"step": 0.1, "safe_distance": 1.0, "collision_distance": 0.3, "mode": "exact"})
    >>> inputs = inputs_of(plan)
    >>> inputs.waypoints, inputs.engine_kwargs()["mode"]
    ([(1, 2), (3, 4)], 'exact')
    """
    # Stored settings were validated on the way in; constructed, not validated again, per request.
    return PlanInputs(rover=rover_of(record), waypoints=[(w["x"], w["y"]) for w in record.waypoints],
                      hazards=engine_hazards(record.hazards), settings=PlanSettings.model_construct(**record.settings))
