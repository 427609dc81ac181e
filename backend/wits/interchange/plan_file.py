"""A whole plan as one JSON document (``"format": "wits-plan"``, ``"version": 1``) that round-trips.

The document names its terrain (id, name, kind, generator parameters or the
DEM's SHA-256, CRS, bounds) rather than carrying it: an import goes onto that
terrain, which must exist and be the same terrain.
"""
from __future__ import annotations

import json
import math
from collections.abc import Callable
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ..errors import NotFoundError, WitsError
from ..jsontext import check_depth
from ..traverse.settings import PlanSettings, Waypoint
from ..rover.geometry import RoverGeometry
from ..rovers import resolve
from .geo import same_crs
from .rows import MAX_HAZARDS, MAX_WAYPOINTS, BadRows, decode, hazard_from, waypoint_from

FORMAT, VERSION = "wits-plan", 1
HAZARD_KEYS = {"x", "y", "z", "radius", "comment", "source"}


class TerrainReference(BaseModel):
    """Which terrain a plan is on; all but ``id`` are checked against it when present."""

    model_config = ConfigDict(extra="ignore", allow_inf_nan=False)
    id: int = Field(ge=1)
    name: str = ""
    kind: str | None = None
    params: dict | None = None
    crs: str | None = None
    bounds: list[float] | None = Field(None, min_length=4, max_length=4)
    dem_sha256: str | None = None


class PlanHazard(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    x: float
    y: float
    z: float | None = None
    radius: float = Field(gt=0, le=1e6)
    comment: str = Field("", max_length=2000)
    source: Literal["manual", "auto"] = "manual"


class PlanDocument(BaseModel):
    """The plan file: name, terrain reference, rover, settings, hazards and waypoints."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    format: Literal["wits-plan"] = FORMAT
    version: Literal[1] = VERSION
    name: str = Field(min_length=1, max_length=200)
    terrain: TerrainReference
    rover: str | RoverGeometry = "m2020"
    settings: PlanSettings = Field(default_factory=PlanSettings)
    hazards: list[PlanHazard] = Field(default_factory=list, max_length=MAX_HAZARDS)
    waypoints: list[Waypoint] = Field(default_factory=list, max_length=MAX_WAYPOINTS)
    source: dict | None = Field(None, description="where the plan was exported from (informative)")


def plan_document(name: str, terrain: dict, rover, settings: dict, hazards, waypoints,
                  source: dict | None = None) -> dict:
    """The plan file as a JSON-ready dict.

    Examples
    --------
    >>> doc = plan_document("drive", {"id": 1, "kind": "synthetic"}, "m2020", {"step": 0.1},
    ...                     [{"x": 1, "y": 2, "radius": 1}], [{"x": 0, "y": 0}, {"x": 5, "y": 5}])
    >>> doc["format"], doc["version"], doc["hazards"][0]
    ('wits-plan', 1, {'x': 1.0, 'y': 2.0, 'z': None, 'radius': 1.0, 'comment': '', 'source': 'manual'})
    """
    return {"format": FORMAT, "version": VERSION, "name": name, "terrain": terrain,
            "rover": rover.model_dump() if isinstance(rover, RoverGeometry) else rover, "settings": dict(settings),
            "hazards": [{"x": float(h["x"]), "y": float(h["y"]), "z": None if h.get("z") is None else float(h["z"]),
                         "radius": float(h["radius"]), "comment": h.get("comment") or "",
                         "source": h.get("source") or "manual"} for h in hazards],
            "waypoints": [{"x": float(w["x"]), "y": float(w["y"])} for w in waypoints],
            **({"source": source} if source else {})}


def read_plan_json(data: bytes | str, terrain_lookup: Callable[[int], dict] | None = None,
                   field: str = "body") -> PlanDocument:
    """A :class:`PlanDocument` from JSON text, every problem reported with its line.

    ``terrain_lookup(id)`` gives the stored terrain's reference (as in the file)
    or raises :class:`~wits.errors.NotFoundError`; with it, the file's terrain
    must match, and hazards and waypoints must lie within its bounds.

    Examples
    --------
    >>> text = json.dumps(plan_document("drive", {"id": 1}, "m2020", {}, [], [{"x": 0, "y": 0}]))
    >>> read_plan_json(text).waypoints[0].x
    0.0
    >>> try:
    ...     read_plan_json(text.replace('"m2020"', '"nope"'))
    ... except WitsError as exc:
    ...     print(exc.rows[0]["field"], exc.rows[0]["message"][:20])
    rover unknown rover 'nope'
    """
    text = decode(data, "plan file")
    bad = BadRows("plan file", text, field=field)
    check_depth(text, field)  # before json.loads recurses (wits.jsontext)
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        bad.add(f"not valid JSON: {exc.msg} (column {exc.colno})", line=exc.lineno)
        bad.check()
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        bad.add(f"not a wits plan file: expected \"format\": \"{FORMAT}\"", path=("format",), field="format")
        bad.check()
    if doc.get("version") != VERSION:
        bad.add(f"version {doc.get('version')!r} is not one this wits reads (it reads {VERSION})",
                path=("version",), field="version")
        bad.check()
    hazards, waypoints = doc.get("hazards", []), doc.get("waypoints", [])
    document = _validate({**doc, "hazards": [], "waypoints": []}, bad)
    reference = document.terrain if document else _reference(doc.get("terrain"))  # checked even if the rest is bad
    bounds = _check_terrain(reference, terrain_lookup, bad) if reference and terrain_lookup else None
    checked_h = _items(hazards, "hazards", hazard_from, bounds, bad, MAX_HAZARDS)
    checked_w = _items(waypoints, "waypoints", waypoint_from, bounds, bad, MAX_WAYPOINTS)
    bad.check()
    return document.model_copy(update={"hazards": [PlanHazard(**h) for h in checked_h],
                                       "waypoints": [Waypoint(**w) for w in checked_w]})


def _validate(doc: dict, bad: BadRows) -> PlanDocument | None:
    rover = doc.get("rover")
    if isinstance(rover, str):  # any text passes the model; only presets are rovers
        try:
            resolve(rover)
        except WitsError as exc:
            bad.add(exc.message, path=("rover",), field="rover")
    try:
        return PlanDocument.model_validate(doc)
    except ValidationError as exc:
        rover_reported = False
        for err in exc.errors():
            loc = tuple(err["loc"])
            if loc[:1] == ("rover",):  # one clear message, not one per branch of the union
                if not rover_reported:
                    rover_reported = True
                    try:
                        resolve(rover)
                    except WitsError as rover_error:
                        inner = rover_error.field if rover_error.field not in (None, "rover") else None
                        bad.add(rover_error.message, path=("rover", *(inner.split(".") if inner else ())),
                                field=f"rover.{inner}" if inner else "rover")
                continue
            bad.add(err["msg"].removeprefix("Value error, "), path=loc,
                    field=".".join(str(p) for p in loc) or "body")
    return None


def _reference(value) -> TerrainReference | None:
    try:
        return TerrainReference.model_validate(value)
    except ValidationError:  # already reported by the document's validation
        return None


def _check_terrain(ref: TerrainReference, lookup, bad: BadRows):
    """The stored terrain's bounds, after checking that it is the terrain the file names."""
    try:
        stored = lookup(ref.id)
    except NotFoundError:
        bad.add(f"there is no terrain {ref.id} here: import the plan where its terrain is, or create the "
                "terrain first and set terrain.id", path=("terrain", "id"), field="terrain.id")
        return None
    differ = []
    if ref.kind and stored.get("kind") and ref.kind != stored["kind"]:
        differ.append(("kind", f"it is a {stored['kind']} terrain, the file's is {ref.kind}"))
    elif ref.kind == "synthetic" and ref.params is not None and ref.params != stored.get("params"):
        differ.append(("params", f"its generator parameters are {stored.get('params')}, the file's {ref.params}"))
    if ref.dem_sha256 and stored.get("dem_sha256") and ref.dem_sha256 != stored["dem_sha256"]:
        differ.append(("dem_sha256", "its DEM file is another (SHA-256 differs)"))
    if bool(ref.crs) != bool(stored.get("crs")) or (ref.crs and not same_crs(ref.crs, stored["crs"])):
        differ.append(("crs", "its CRS differs from the file's"))
    if ref.bounds and stored.get("bounds") and not all(math.isclose(a, b, abs_tol=1e-6)
                                                       for a, b in zip(ref.bounds, stored["bounds"])):
        differ.append(("bounds", f"its bounds are {stored['bounds']}, the file's {ref.bounds}"))
    for key, message in differ:
        bad.add(f"terrain {ref.id} is not the terrain of this plan: {message}", path=("terrain", key),
                field=f"terrain.{key}")
    return stored.get("bounds")


def _items(items, key: str, parse, bounds, bad: BadRows, limit: int) -> list[dict]:
    if not isinstance(items, list):
        bad.add(f"{key} must be a list", path=(key,), field=key)
        return []
    if len(items) > limit:
        bad.add(f"more than {limit:,} {key}", path=(key,), field=key)
        return []
    out = []
    allowed = HAZARD_KEYS if key == "hazards" else {"x", "y"}
    for i, item in enumerate(items):
        if not isinstance(item, dict):
            bad.add("must be an object", path=(key, i), field=f"{key}[{i}]")
            continue
        for extra in sorted(set(item) - allowed):
            bad.add(f"unknown field {extra!r}", path=(key, i, extra), field=f"{key}[{i}].{extra}")
        problems: list = []
        value = parse(item, bounds, problems)
        for name, message in problems:
            bad.add(message, path=(key, i, name), field=f"{key}[{i}].{name}")
        if value is not None:
            out.append(value)
    return out
