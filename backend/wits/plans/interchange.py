"""Plan exports and imports between stored records and the file formats of :mod:`wits.interchange`.

Routes call these; the caller commits. An import parses and checks the whole
file before anything is written, so a bad file changes nothing.
"""
from __future__ import annotations

import json
from collections.abc import Callable
from datetime import datetime, timezone
from pathlib import Path

from ..version import __version__
from .. import interchange as fmt
from ..errors import InputError
from ..storage import plans as store
from ..terrain import Terrain
from . import service
from .presentation import hazard_json
from .schema import PlanCreate, Waypoint, WaypointsIn

CSV, GEOJSON = "text/csv; charset=utf-8", "application/geo+json"
EXPORTS = {"plan.json": "application/json", "hazards.geojson": GEOJSON, "hazards.csv": CSV,
           "waypoints.geojson": GEOJSON, "waypoints.csv": CSV, "poses.csv": CSV, "path.geojson": GEOJSON,
           "path.kml": "application/vnd.google-earth.kml+xml"}
NEEDS_SIMULATION = {"poses.csv", "path.geojson", "path.kml"}


def terrain_ref(record) -> dict:
    """How a plan file names its terrain: id and name, and what identifies it beyond its id."""
    info = record.info or {}
    ref = {"id": record.id, "name": record.name, "kind": record.kind, "params": record.params,
           "crs": info.get("crs"), "bounds": info.get("bounds"), "body": info.get("body")}
    if record.dem_file:  # uploads are stored under their content hash
        ref["dem_sha256"] = Path(record.dem_file).stem
    return ref


def _hazards(plan) -> list[dict]:
    return [{"x": h.x, "y": h.y, "z": h.z, "radius": h.radius, "comment": h.comment, "source": h.source}
            for h in plan.hazards]


def _json(doc: dict) -> bytes:
    return (json.dumps(doc, indent=1, ensure_ascii=False, allow_nan=False) + "\n").encode()


def export_file(name: str, plan, terrain_record, simulation: dict | None) -> tuple[bytes, str]:
    """The file ``name`` (one of :data:`EXPORTS`) of a plan, and its media type.

    ``simulation`` is the plan's simulation JSON (needed for poses and path).
    """
    if name not in EXPORTS:
        raise InputError(f"no export {name!r}; one of {', '.join(EXPORTS)}", field="name")
    crs = (terrain_record.info or {}).get("crs")
    if name in NEEDS_SIMULATION and not (simulation and simulation.get("samples")):
        raise InputError(f"{name} needs a path: {(simulation or {}).get('message') or 'no simulation'}",
                         field="waypoints")
    if name == "plan.json":
        source = {"plan_id": plan.id, "revision": plan.revision, "wits_version": __version__,
                  "exported_at": datetime.now(timezone.utc).isoformat(timespec="seconds")}
        content = _json(fmt.plan_document(plan.name, terrain_ref(terrain_record), service.rover_of(plan),
                                          plan.settings, _hazards(plan), plan.waypoints, source))
    elif name == "hazards.geojson":
        content = _json(fmt.hazards_geojson(_hazards(plan), crs))
    elif name == "hazards.csv":
        content = fmt.hazards_csv(_hazards(plan)).encode()
    elif name == "waypoints.geojson":
        content = _json(fmt.waypoints_geojson(plan.waypoints, crs))
    elif name == "waypoints.csv":
        content = fmt.waypoints_csv(plan.waypoints).encode()
    elif name == "poses.csv":
        content = fmt.poses_csv(simulation["samples"]).encode()
    elif name == "path.geojson":
        content = _json(fmt.path_geojson(simulation["samples"], simulation["segments"], crs, name=plan.name))
    else:
        content = fmt.path_kml(simulation["samples"], simulation["segments"], crs, name=plan.name).encode()
    return content, EXPORTS[name]


def import_plan(db, data: bytes, load_terrain: Callable[[int], Terrain], user):
    """A new plan from a plan file, on the terrain the file names (which must exist here and be that terrain)."""
    doc = fmt.read_plan_json(data, lambda terrain_id: terrain_ref(store.get_terrain(db, terrain_id)))
    plan = service.create_plan(db, PlanCreate(name=doc.name, terrain_id=doc.terrain.id, rover=doc.rover,
                                              settings=doc.settings), user)
    hazards = [h.model_dump() for h in doc.hazards]
    if hazards:
        terrain = load_terrain(doc.terrain.id) if any(h["z"] is None for h in hazards) else None
        rows = service.with_heights(terrain, hazards, user.username) if terrain else \
            [h | {"author": user.username} for h in hazards]
        store.add_hazards(db, plan, rows)
    plan.waypoints = [w.model_dump() for w in doc.waypoints]
    db.flush()
    db.refresh(plan)
    # Revision 1 holds the file's hazards and waypoints: its event says so, for the history's replay.
    created = store.event_at(db, plan.id, plan.revision)
    created.payload = {**created.payload, "waypoints": plan.waypoints,
                       "hazards": [hazard_json(h) for h in plan.hazards]}
    db.flush()
    return plan


def _points(kind: str, terrain: Terrain, data: bytes, filename: str | None, content_type: str | None):
    items = fmt.read_points(data, kind, filename, content_type, bounds=terrain.bounds, crs=terrain.crs)
    if not items:
        raise InputError(f"the file holds no {kind}", field="file")
    return items


def import_hazards(db, plan, terrain: Terrain, data: bytes, filename: str | None, content_type: str | None,
                   based_on: int | None, user):
    """Add every hazard of a CSV or GeoJSON file in one revision; returns ``(records added, event)``."""
    hazards = _points("hazards", terrain, data, filename, content_type)
    ids, event = service.add_hazards(db, plan, terrain, hazards, based_on, user)
    added = set(ids)
    return [h for h in plan.hazards if h.id in added], event


def import_waypoints(db, plan, terrain: Terrain, data: bytes, filename: str | None, content_type: str | None,
                     based_on: int | None, user):
    """Replace the plan's waypoints by those of a CSV or GeoJSON file; returns ``(count, event)``."""
    waypoints = _points("waypoints", terrain, data, filename, content_type)
    event = service.set_waypoints(db, plan, terrain, WaypointsIn(waypoints=[Waypoint(**w) for w in waypoints]),
                                  based_on, user)
    return len(waypoints), event
