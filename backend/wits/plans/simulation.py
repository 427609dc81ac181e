"""Simulation results as JSON-ready column arrays (DESIGN §8), cached per plan revision."""
from __future__ import annotations

import threading
from collections import OrderedDict

import numpy as np

from ..traverse import Hazard, SimulationResult, simulate


def to_json(result: SimulationResult) -> dict:
    """Columns as lists; NaN and infinities (no pose, no hazard) become null."""
    samples = {}
    for name, column in result.samples.items():
        a = np.asarray(column)
        if a.dtype.kind == "f":
            rounded = np.round(a, 6)
            samples[name] = np.where(np.isfinite(rounded), rounded, None).tolist()
        else:
            samples[name] = a.tolist()
    return {
        "samples": samples,
        "segments": [{"start_s": a, "end_s": b, "class": c} for a, b, c in result.segments],
        "violations": result.violations,
        "summary": result.summary,
        "hazards": [h.model_dump() for h in result.hazards],
        "turns": result.turns,
    }


class ResultCache:
    """The last simulations, keyed by (plan id, revision): a revision never changes."""

    def __init__(self, size: int = 32):
        self.size = size
        self._items: OrderedDict[tuple[int, int], dict] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key):
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                return self._items[key]
        return None

    def put(self, key, value) -> None:
        with self._lock:
            self._items[key] = value
            while len(self._items) > self.size:
                self._items.popitem(last=False)


def simulate_plan(plan, terrain) -> dict:
    """The plan's simulation as JSON, or an empty one naming what is missing."""
    if len(plan.waypoints) < 2:
        return {"revision": plan.revision, "samples": None, "segments": [], "violations": [], "summary": None,
                "hazards": [], "turns": [], "message": "the plan needs at least two waypoints"}
    rover = plan.rover.get("key") or plan.rover["geometry"]
    hazards = [Hazard(x=h.x, y=h.y, z=h.z, radius=h.radius, comment=h.comment) for h in plan.hazards]
    s = plan.settings
    result = simulate(terrain, rover, [(w["x"], w["y"]) for w in plan.waypoints], hazards, step=s["step"],
                      safe_distance=s["safe_distance"], collision_distance=s["collision_distance"], mode=s["mode"])
    return {"revision": plan.revision, **to_json(result)}


def simulate_request(data, terrain) -> dict:
    """The stateless ``POST /api/simulate`` (a :class:`~wits.plans.schema.SimulateIn`) as JSON."""
    hazards = [Hazard(x=h.x, y=h.y, z=h.z, radius=h.radius, comment=h.comment) for h in data.hazards]
    result = simulate(terrain, data.rover, [(w.x, w.y) for w in data.waypoints], hazards, step=data.step,
                      safe_distance=data.safe_distance, collision_distance=data.collision_distance, mode=data.mode)
    return to_json(result)
