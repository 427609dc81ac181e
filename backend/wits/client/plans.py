"""Client methods for plans, their hazards and their waypoints.

Writes to existing state name what they are based on, sent as ``If-Match``:

- ``version=``: the version of the object the write changes (``hazard.version``,
  ``waypoints.version``, ``plan.settings_version``, ``plan.version`` for the name
  and rover), or a plan revision at which you read it. Only a change to the same
  object since refuses the write: :class:`~wits.errors.EditConflict` carrying
  the object as it is now (``current``), who changed it and when.
- ``revision=``: the plan revision. Any change to the plan since refuses it:
  :class:`~wits.errors.ConflictError` carrying ``current_revision``.
  ``revision="latest"`` fetches the plan's current revision just before the
  write: that opts out of the conflict check (the write wins over changes you
  have not seen), so use it only when you mean it.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Literal

from ..errors import InputError
from ..jobs.schema import DriveSent
from ..plans.schema import Change, Hazard, Plan
from ..plans.status_schema import PlanStatus
from .http import Transport, based_on
from .models import HazardWrite, Waypoints

Revision = int | Literal["latest"]


def _dump(value):
    return value.model_dump(mode="json") if hasattr(value, "model_dump") else value


def points(waypoints, field: str = "waypoints") -> list[dict]:
    """Waypoints given as (x, y) pairs, an (n, 2) array, ``{"x", "y"}`` mappings or models, as JSON.

    Examples
    --------
    >>> points([(1, 2), {"x": 3.5, "y": 4}])
    [{'x': 1.0, 'y': 2.0}, {'x': 3.5, 'y': 4.0}]
    """
    out = []
    for i, w in enumerate(waypoints):
        try:
            if isinstance(w, Mapping):
                x, y = w["x"], w["y"]
            elif hasattr(w, "x") and hasattr(w, "y"):
                x, y = w.x, w.y
            else:
                x, y = w
            x, y = float(x), float(y)
        except (TypeError, ValueError, KeyError):
            raise InputError(f"must be an (x, y) pair, got {w!r}", field=f"{field}[{i}]") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise InputError(f"must be finite, got ({x}, {y})", field=f"{field}[{i}]")
        out.append({"x": x, "y": y})
    return out


class PlanMethods:
    _t: Transport

    def plans(self) -> list[Plan]:
        return [Plan.model_validate(p) for p in self._t.json("GET", "/api/plans")]

    def plan(self, plan_id: int) -> Plan:
        return Plan.model_validate(self._t.json("GET", f"/api/plans/{int(plan_id)}"))

    def create_plan(self, name: str, terrain_id: int, rover="m2020", settings=None) -> Plan:
        """Planner: a new plan on a stored terrain; ``rover`` a preset key or a geometry.

        ``settings`` (a :class:`~wits.plans.schema.PlanSettings` or a dict of
        ``step, safe_distance, collision_distance, mode``) default to the server's.
        """
        body = {"name": name, "terrain_id": int(terrain_id), "rover": _dump(rover)}
        if settings is not None:
            body["settings"] = _dump(settings)
        return Plan.model_validate(self._t.json("POST", "/api/plans", json=body))

    def update_plan(self, plan_id: int, *, revision: Revision | None = None, version: int | None = None,
                    name: str | None = None, rover=None, settings=None) -> Plan:
        """Planner: change the name, rover or settings (whole settings object); returns the plan.

        ``version``: ``plan.settings_version`` when changing the settings, ``plan.version`` the name or
        rover (or a revision at which both were read)."""
        body = {k: _dump(v) for k, v in {"name": name, "rover": rover, "settings": settings}.items() if v is not None}
        base = based_on(self._t, plan_id, revision, version)
        return Plan.model_validate(self._t.json("PATCH", f"/api/plans/{int(plan_id)}", json=body, **base))

    def delete_plan(self, plan_id: int, *, revision: Revision) -> None:
        """Planner: delete the plan with its hazards, waypoints and history."""
        self._t.json("DELETE", f"/api/plans/{int(plan_id)}", **based_on(self._t, plan_id, revision))

    def hazards(self, plan_id: int) -> list[Hazard]:
        return [Hazard.model_validate(h) for h in self._t.json("GET", f"/api/plans/{int(plan_id)}/hazards")]

    def hazard(self, plan_id: int, hazard_id: int) -> Hazard:
        return Hazard.model_validate(self._t.json("GET", f"/api/plans/{int(plan_id)}/hazards/{int(hazard_id)}"))

    def add_hazard(self, plan_id: int, x: float, y: float, radius: float, *, z: float | None = None,
                   comment: str = "", source: str = "manual", revision: Revision | None = None) -> HazardWrite:
        """Scientist: a new hazard zone (``z`` left out: the terrain height at the centre).

        Adding needs no base revision; give one to add only if the plan has not changed since.
        """
        body = {"x": x, "y": y, "z": z, "radius": radius, "comment": comment, "source": source}
        base = based_on(self._t, plan_id, revision, needed=False)
        answer = self._t.json("POST", f"/api/plans/{int(plan_id)}/hazards", json=body, **base)
        return HazardWrite.model_validate(answer)

    def update_hazard(self, plan_id: int, hazard_id: int, *, revision: Revision | None = None,
                      version: int | None = None, x: float | None = None, y: float | None = None,
                      radius: float | None = None, z: float | None = None,
                      comment: str | None = None) -> HazardWrite:
        """Scientist: change a hazard; fields left out keep their value.

        ``version``: the hazard's ``version`` as you read it (refused only if it changed since).
        ``z`` left out keeps the hazard's height, unless the centre moves: then
        it becomes the terrain height at the new centre.
        """
        base = based_on(self._t, plan_id, revision, version)
        old = self.hazard(plan_id, hazard_id)
        moved = (x is not None and x != old.x) or (y is not None and y != old.y)
        body = {"x": old.x if x is None else x, "y": old.y if y is None else y,
                "radius": old.radius if radius is None else radius,
                "z": z if z is not None else (None if moved else old.z),
                "comment": old.comment if comment is None else comment}
        answer = self._t.json("PUT", f"/api/plans/{int(plan_id)}/hazards/{int(hazard_id)}", json=body, **base)
        return HazardWrite.model_validate(answer)

    def delete_hazard(self, plan_id: int, hazard_id: int, *, revision: Revision | None = None,
                      version: int | None = None) -> int:
        """Scientist: delete a hazard (``version``: its version as you read it); returns the plan's new revision."""
        base = based_on(self._t, plan_id, revision, version)
        return int(self._t.json("DELETE", f"/api/plans/{int(plan_id)}/hazards/{int(hazard_id)}",
                                **base)["revision"])

    def waypoints(self, plan_id: int) -> Waypoints:
        """The plan's waypoints and the revision they were read at."""
        body = self._t.json("GET", f"/api/plans/{int(plan_id)}/waypoints")
        return Waypoints.model_validate(body)

    def set_waypoints(self, plan_id: int, waypoints, *, revision: Revision | None = None,
                      version: int | None = None) -> Change:
        """Scientist: replace the waypoints (``[(x, y), ...]``, an (n, 2) array, dicts or models).

        ``version``: the waypoints' ``version`` as you read them (``plan.waypoints_version``)."""
        base = based_on(self._t, plan_id, revision, version)
        body = self._t.json("PUT", f"/api/plans/{int(plan_id)}/waypoints", json={"waypoints": points(waypoints)},
                            **base)
        return Change.model_validate(body)

    # -- status and approval (docs/approval.md) --

    def status(self, plan_id: int) -> PlanStatus:
        """The plan's status: draft, approved (which revision, by whom), sent (which revision, its job), executed."""
        return PlanStatus.model_validate(self._t.json("GET", f"/api/plans/{int(plan_id)}/status"))

    def approve(self, plan_id: int, revision: int) -> PlanStatus:
        """Planner: approve ``revision``, the plan's current one (the one you reviewed).

        A newer revision is a :class:`~wits.errors.ConflictError` (``current_revision``: review that one);
        a plan that is not a draft a :class:`~wits.errors.StatusConflict`."""
        body = {"revision": int(revision)}
        return PlanStatus.model_validate(self._t.json("POST", f"/api/plans/{int(plan_id)}/approval", json=body))

    def withdraw_approval(self, plan_id: int) -> PlanStatus:
        """Planner: withdraw the approval of an approved (not yet sent) plan: it is a draft again."""
        return PlanStatus.model_validate(self._t.json("DELETE", f"/api/plans/{int(plan_id)}/approval"))

    def send(self, plan_id: int, revision: int) -> DriveSent:
        """Planner: send the approved ``revision`` to the rover; returns the status (sent) and the drive ``job``
        (follow it with :meth:`job`)."""
        body = {"revision": int(revision)}
        return DriveSent.model_validate(self._t.json("POST", f"/api/plans/{int(plan_id)}/send", json=body))
