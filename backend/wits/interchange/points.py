"""Hazards and waypoints as CSV and as GeoJSON point features, in the terrain's own CRS.

CSV: a header row (``x,y,z,radius,comment,source`` for hazards, ``x,y`` for
waypoints; ``z``, ``comment`` and ``source`` may be left out, columns in any
order, other columns ignored). GeoJSON: a FeatureCollection of Point
features; hazards carry ``radius``, ``z``, ``comment`` and ``source`` as
properties. Readers check every row and raise one
:class:`~wits.errors.ImportRowsError` listing all bad ones.
"""
from __future__ import annotations

import csv
import io
import json

from ..jsontext import check_depth
from .cells import inert, restore
from .geo import crs_member, same_crs
from .jsonlines import dotted
from .rows import MAX_HAZARDS, MAX_WAYPOINTS, BadRows, decode, hazard_from, waypoint_from

HAZARD_COLUMNS = ("x", "y", "z", "radius", "comment", "source")
WAYPOINT_COLUMNS = ("x", "y")
_KINDS = {"hazards": (HAZARD_COLUMNS, ("x", "y", "radius"), hazard_from, MAX_HAZARDS),
          "waypoints": (WAYPOINT_COLUMNS, ("x", "y"), waypoint_from, MAX_WAYPOINTS)}


TEXT_COLUMNS = ("comment", "source")  # written inert for spreadsheets (interchange/cells.py), restored on import


def _cell(value) -> str:
    if value is None:
        return ""
    return repr(float(value)) if isinstance(value, (int, float)) else inert(str(value))


def _write_csv(rows, columns) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\r\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_cell(row.get(c)) for c in columns])
    return out.getvalue()


def hazards_csv(hazards) -> str:
    """Hazards (dicts with ``x, y, z, radius, comment, source``) as CSV text.

    Examples
    --------
    >>> hazards_csv([{"x": 1, "y": 2.5, "z": None, "radius": 0.5, "comment": "rock", "source": "manual"}])
    'x,y,z,radius,comment,source\\r\\n1.0,2.5,,0.5,rock,manual\\r\\n'
    """
    return _write_csv(hazards, HAZARD_COLUMNS)


def waypoints_csv(waypoints) -> str:
    """Waypoints (dicts with ``x, y``) as CSV text, in drive order."""
    return _write_csv(waypoints, WAYPOINT_COLUMNS)


def read_csv(data: bytes | str, kind: str, bounds=None, what: str | None = None) -> list[dict]:
    """Hazards or waypoints (``kind``) from CSV; every bad row is reported with its file line.

    Examples
    --------
    >>> read_csv("x,y\\n1,2\\n3,4\\n", "waypoints")
    [{'x': 1.0, 'y': 2.0}, {'x': 3.0, 'y': 4.0}]
    >>> try:
    ...     read_csv("x,y,radius\\n1,2,0\\n1,2,1\\n5,x,1\\n", "hazards")
    ... except Exception as exc:
    ...     print([(r["line"], r["message"]) for r in exc.rows])
    [(2, 'radius must be > 0, got 0.0'), (4, "y must be a number, got 'x'")]
    """
    columns, required, parse, limit = _KINDS[kind]
    what = what or f"{kind} CSV"
    text = decode(data, what)
    bad = BadRows(what)
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        header = [h.strip().lower() for h in next(reader, [])]
    except csv.Error as exc:
        header = []
        bad.add(f"unreadable header: {exc}", line=1)
    missing = [c for c in required if c not in header]
    if missing:
        bad.add(f"the header row must name the columns {', '.join(required)}; missing {', '.join(missing)}"
                + (f" (found {', '.join(h for h in header if h) or 'nothing'})" if header else ""), line=1)
    if bad:
        bad.check()
    known = {c: header.index(c) for c in columns if c in header}
    out, line = [], reader.line_num
    try:
        for record in reader:
            first, line = line + 1, reader.line_num  # a quoted comment may span lines
            if not any(cell.strip() for cell in record):
                continue
            if len(record) != len(header):
                bad.add(f"expected {len(header)} values, got {len(record)}", line=first)
                continue
            problems: list = []
            values = {c: restore(record[i]) if c in TEXT_COLUMNS else record[i] for c, i in known.items()}
            item = parse(values, bounds, problems)
            for column, message in problems:
                bad.add(message, line=first, field=column)
            if item is not None:
                out.append(item)
            if len(out) + len(bad.rows) > limit:
                bad.add(f"more than {limit:,} {kind} in one file", line=first)
                break
    except csv.Error as exc:
        bad.add(f"unreadable CSV: {exc}", line=reader.line_num)
    bad.check()
    return out


def hazards_geojson(hazards, crs: str | None = None) -> dict:
    """Hazards as a GeoJSON FeatureCollection of Point features in the terrain's CRS.

    ``crs`` (WKT) goes into a ``crs`` member; RFC 7946 GeoJSON is WGS 84, but a
    planetary terrain's projected metres are the plan's frame, so they are kept.

    Examples
    --------
    >>> fc = hazards_geojson([{"x": 1, "y": 2, "z": 0.5, "radius": 1.5, "comment": "", "source": "auto"}])
    >>> fc["features"][0]["geometry"], fc["features"][0]["properties"]["radius"]
    ({'type': 'Point', 'coordinates': [1.0, 2.0]}, 1.5)
    """
    features = [{"type": "Feature", "geometry": {"type": "Point", "coordinates": [float(h["x"]), float(h["y"])]},
                 "properties": {"radius": h["radius"], "z": h.get("z"), "comment": h.get("comment") or "",
                                "source": h.get("source") or "manual"}} for h in hazards]
    return _collection("hazards", features, crs)


def waypoints_geojson(waypoints, crs: str | None = None) -> dict:
    """Waypoints as Point features in drive order (``index`` is informative; the order is the features')."""
    features = [{"type": "Feature", "geometry": {"type": "Point", "coordinates": [float(w["x"]), float(w["y"])]},
                 "properties": {"index": i}} for i, w in enumerate(waypoints)]
    return _collection("waypoints", features, crs)


def _collection(name: str, features: list, crs: str | None) -> dict:
    member = crs_member(crs)
    return {"type": "FeatureCollection", "name": name, **({"crs": member} if member else {}), "features": features}


def read_geojson(data: bytes | str, kind: str, bounds=None, crs: str | None = None,
                 what: str | None = None) -> list[dict]:
    """Hazards or waypoints from a GeoJSON FeatureCollection, every bad feature reported with its line.

    Hazards are Point features; waypoints Points (one each) or LineStrings (their
    vertices), in feature order. A ``crs`` member must name the terrain's CRS;
    without one the coordinates are taken to be in it.

    Examples
    --------
    >>> text = json.dumps(waypoints_geojson([{"x": 1, "y": 2}, {"x": 3, "y": 4}]))
    >>> read_geojson(text, "waypoints")
    [{'x': 1.0, 'y': 2.0}, {'x': 3.0, 'y': 4.0}]
    """
    _, _, parse, limit = _KINDS[kind]
    what = what or f"{kind} GeoJSON"
    text = decode(data, what)
    bad = BadRows(what, text)
    check_depth(text, "file")  # before json.loads recurses (wits.jsontext)
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        bad.add(f"not valid JSON: {exc.msg} (column {exc.colno})", line=exc.lineno)
        bad.check()
    if not isinstance(doc, dict) or doc.get("type") != "FeatureCollection" or not isinstance(doc.get("features"),
                                                                                            list):
        bad.add("expected a GeoJSON FeatureCollection with a 'features' list", path=())
        bad.check()
    _check_crs(doc.get("crs"), crs, bad)
    out: list[dict] = []
    for i, feature in enumerate(doc["features"]):
        for problem_path, message, item in _feature_items(feature, kind, parse, bounds, i):
            if item is not None:
                out.append(item)
            else:
                bad.add(message, path=problem_path, field=dotted(problem_path), feature=i)
        if len(out) > limit:
            bad.add(f"more than {limit:,} {kind} in one file", path=("features", i), feature=i)
            break
    bad.check()
    return out


def _check_crs(member, terrain_crs: str | None, bad: BadRows) -> None:
    if member is None:
        return
    name = (member.get("properties") or {}).get("name") if isinstance(member, dict) else None
    if not isinstance(name, str):
        bad.add("'crs' must be {\"type\": \"name\", \"properties\": {\"name\": ...}}", path=("crs",), field="crs")
    elif terrain_crs is None:
        bad.add("the file names a CRS but the terrain has none (local metres); drop the 'crs' member",
                path=("crs",), field="crs")
    elif not same_crs(name, terrain_crs):
        bad.add("the file's CRS is not the terrain's; reproject the file to the terrain's CRS", path=("crs",),
                field="crs")


def _feature_items(feature, kind: str, parse, bounds, i: int):
    """``(path, message, item)`` per point of one feature: an item, or a problem with item None."""
    at = ("features", i)
    if not isinstance(feature, dict) or feature.get("type") != "Feature" or not isinstance(feature.get("geometry"),
                                                                                          dict):
        return [(at, "expected a Feature with a geometry", None)]
    geometry, props = feature["geometry"], feature.get("properties") or {}
    if not isinstance(props, dict):
        return [(at + ("properties",), "properties must be an object", None)]
    allowed = ("Point",) if kind == "hazards" else ("Point", "LineString")
    if geometry.get("type") not in allowed:
        return [(at + ("geometry", "type"), f"the geometry must be a {' or '.join(allowed)}, "
                 f"got {geometry.get('type')!r}", None)]
    coords = geometry.get("coordinates")
    points = [coords] if geometry["type"] == "Point" else coords
    if not isinstance(points, list) or not points:
        return [(at + ("geometry", "coordinates"), "coordinates must be a list", None)]
    results = []
    for k, point in enumerate(points):
        where = at + ("geometry", "coordinates") + (() if geometry["type"] == "Point" else (k,))
        if not isinstance(point, list) or len(point) not in (2, 3):
            results.append((where, "a position must be [x, y] or [x, y, z]", None))
            continue
        values = {"x": point[0], "y": point[1]}
        if kind == "hazards":
            values.update({k2: props.get(k2) for k2 in ("radius", "z", "comment", "source")})
            if values["z"] is None and len(point) == 3:
                values["z"] = point[2]
        problems: list = []
        item = parse(values, bounds, problems)
        for name, message in problems:
            path = where if name in ("x", "y") else at + ("properties", name)
            results.append((path, message, None))
        if item is not None:
            results.append((where, "", item))
    return results
