"""Client methods for what is computed from a plan: its simulation, the stateless simulate, GeoJSON, events."""
from __future__ import annotations

import math
from collections.abc import Mapping

from ..errors import InputError, ServerError
from ..plans.columnar import MEDIA_TYPE as ARROW
from .events import EventStream
from .http import Transport
from .models import PlanState, Simulation
from .plans import _dump, points

HAZARD_FIELDS = ("x", "y", "z", "radius", "comment")


def zones(hazards) -> list[dict]:
    """Hazards as ``wits.Hazard``, the server's hazards or mappings, reduced to what a simulation reads.

    Examples
    --------
    >>> import wits
    >>> zones([wits.Hazard(x=1, y=2, radius=0.5), {"x": 3, "y": 4, "radius": 1, "id": 7}])
    [{'x': 1.0, 'y': 2.0, 'z': None, 'radius': 0.5, 'comment': ''}, {'x': 3, 'y': 4, 'radius': 1}]
    """
    out = []
    for i, h in enumerate(hazards):
        h = _dump(h)
        if not isinstance(h, Mapping):
            raise InputError(f"must be a wits.Hazard or a mapping of its fields, got {h!r}", field=f"hazards[{i}]")
        for key in ("x", "y", "radius", "z"):
            if isinstance(h.get(key), float) and not math.isfinite(h[key]):
                raise InputError(f"must be finite, got {h[key]}", field=f"hazards[{i}].{key}")
        out.append({k: h[k] for k in HAZARD_FIELDS if k in h})
    return out


# The columns come as an Arrow stream (a tenth of the parsing of their JSON); a server that only has
# JSON answers JSON, which is read the same way.
BINARY = {"Accept": f"{ARROW}, application/json;q=0.5"}


def _is_arrow(response) -> bool:
    return response.headers.get("content-type", "").startswith(ARROW)


def _json(response):
    try:
        return response.json()
    except ValueError:
        raise ServerError(f"the answer is {response.headers.get('content-type')}, not JSON") from None


def _simulation(response) -> Simulation:
    return Simulation.from_arrow(response.content) if _is_arrow(response) else Simulation.from_json(_json(response))


class ResultMethods:
    _t: Transport

    def simulation(self, plan_id: int) -> Simulation:
        """The plan's simulation at its current revision (``.revision`` says which); numpy columns.

        A plan with fewer than two waypoints has none: empty ``samples`` and a ``message``.
        """
        return _simulation(self._t.request("GET", f"/api/plans/{int(plan_id)}/simulation", headers=BINARY))

    def plan_state(self, plan_id: int) -> PlanState:
        """The plan, its hazards, its waypoints and its simulation, all of one revision, in one request."""
        r = self._t.request("GET", f"/api/plans/{int(plan_id)}/state", headers=BINARY)
        return PlanState.from_arrow(r.content) if _is_arrow(r) else PlanState.from_json(_json(r))

    def simulate(self, terrain_id: int, waypoints, hazards=(), *, rover="m2020", step: float = 0.05,
                 safe_distance: float = 1.0, collision_distance: float = 0.3, mode: str = "exact"
                 ) -> Simulation:
        """``wits.simulate`` on a stored terrain, run by the server; nothing is saved."""
        body = {"terrain_id": int(terrain_id), "rover": _dump(rover), "waypoints": points(waypoints),
                "hazards": zones(hazards), "step": step, "safe_distance": safe_distance,
                "collision_distance": collision_distance, "mode": mode}
        return _simulation(self._t.request("POST", "/api/simulate", json=body, headers=BINARY))

    def export_geojson(self, plan_id: int) -> dict:
        """Hazards, waypoints, the path and its classified spans as GeoJSON, in the terrain's CRS."""
        return self._t.json("GET", f"/api/plans/{int(plan_id)}/export.geojson")

    def events(self, plan_id: int, after: int | None = None, *, timeout: float | None = None) -> EventStream:
        """Iterate over the plan's changes as they happen (:class:`~wits.client.events.EventStream`).

        ``after`` replays the events after that event id first (resume a
        stream); without it the stream starts with the next change. ``timeout``
        bounds each wait for an event (:class:`TimeoutError`).

        Examples
        --------
        >>> with client.events(plan.id) as stream:          # doctest: +SKIP
        ...     for event in stream:
        ...         print(event.kind, event.revision, event.author)
        """
        path = f"/api/plans/{int(plan_id)}"
        base = self._t.url.replace("http://", "ws://", 1).replace("https://", "wss://", 1)
        return EventStream(f"{base}{path}/events", self._t.token, after=after, timeout=timeout,
                           open_timeout=self._t.timeout, explain=lambda: self._t.request("GET", path))
