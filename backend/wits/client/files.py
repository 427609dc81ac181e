"""Client methods for plan files (export, import) and the plan tools (hazard detection, route repair).

An import checks the whole file first; a file with bad rows raises
:class:`~wits.errors.ImportRowsError` whose ``rows`` list every bad one
(``{"line", "message", "field"}``), and nothing is imported.
"""
from __future__ import annotations

import os
from pathlib import Path

from ..errors import InputError
from ..plans.schema import ImportResult, Plan
from .http import Transport, based_on
from .models import Detection, Proposal

EXPORTS = ("plan.json", "hazards.geojson", "hazards.csv", "waypoints.geojson", "waypoints.csv", "poses.csv",
           "path.geojson", "path.kml")
MEDIA = {".csv": "text/csv", ".geojson": "application/geo+json", ".json": "application/json"}


def _content(file, filename: str | None) -> tuple[str, bytes]:
    """``(name, bytes)`` of a file given as a path or as bytes (then ``filename`` tells its format)."""
    if isinstance(file, (bytes, bytearray)):
        return filename or "upload", bytes(file)
    path = Path(file)
    if not path.is_file():
        raise InputError(f"{path}: no such file", field="file")
    return filename or path.name, path.read_bytes()


class FileMethods:
    _t: Transport

    def export_file(self, plan_id: int, name: str, to: str | os.PathLike | None = None) -> bytes:
        """The plan as one of :data:`EXPORTS` (``"plan.json"``, ``"hazards.csv"``, ``"poses.csv"``, ...).

        Returns the file's bytes; with ``to``, also writes them there.
        """
        if name not in EXPORTS:
            raise InputError(f"no export {name!r}; one of {', '.join(EXPORTS)}", field="name")
        content = self._t.request("GET", f"/api/plans/{int(plan_id)}/export/{name}").content
        if to is not None:
            Path(to).write_bytes(content)
        return content

    def import_plan(self, file, *, filename: str | None = None) -> Plan:
        """Planner: a new plan from a plan file (as exported as ``plan.json``), on the terrain it names."""
        _, data = _content(file, filename)
        return Plan.model_validate(self._t.json("POST", "/api/plans/import", content=data,
                                                headers={"Content-Type": "application/json"}))

    def import_hazards(self, plan_id: int, file, *, filename: str | None = None,
                       revision: int | str | None = None) -> ImportResult:
        """Scientist: add every hazard of a CSV or GeoJSON file in one revision (or none, if a row is bad)."""
        base = based_on(self._t, plan_id, revision, needed=False)
        return self._upload("POST", f"/api/plans/{int(plan_id)}/hazards/import", file, filename, base)

    def import_waypoints(self, plan_id: int, file, *, revision: int | str | None = None, version: int | None = None,
                         filename: str | None = None) -> ImportResult:
        """Scientist: replace the waypoints by those of a CSV or GeoJSON file (``version``: the waypoints')."""
        base = based_on(self._t, plan_id, revision, version)
        return self._upload("PUT", f"/api/plans/{int(plan_id)}/waypoints/import", file, filename, base)

    def _upload(self, method: str, path: str, file, filename: str | None, base: dict) -> ImportResult:
        name, data = _content(file, filename)
        media = MEDIA.get(Path(name).suffix.lower(), "application/octet-stream")
        body = self._t.json(method, path, files={"file": (name, data, media)}, **base)
        return ImportResult.model_validate(body)

    def detect(self, plan_id: int, **thresholds) -> Detection:
        """Scientist: hazards the plan's terrain suggests for its rover (nothing is stored).

        Thresholds left out default to the rover's (``step_m``, ``slope_deg``,
        ``roughness_m``, ``rock_fraction``, ``window_m``; docs/detection.md);
        ``region=[x_min, y_min, x_max, y_max]`` limits the search. Accept a
        suggestion by adding it: ``add_hazard(..., source="auto")``.
        """
        body = {k: v for k, v in thresholds.items() if v is not None}
        return Detection.model_validate(self._t.json("POST", f"/api/plans/{int(plan_id)}/detect", json=body))

    def repair(self, plan_id: int, *, keep_waypoints: bool = False) -> Proposal:
        """A route from the plan's first to its last waypoint that simulates all safe (nothing changes).

        Accept it with ``set_waypoints(plan_id, proposal.waypoints, revision=proposal.revision)``: a
        plan changed since the proposal refuses it (:class:`~wits.errors.ConflictError`).
        """
        body = {"keep_waypoints": bool(keep_waypoints)}
        return Proposal.model_validate(self._t.json("POST", f"/api/plans/{int(plan_id)}/repair", json=body))
