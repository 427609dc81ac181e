"""A plan as GeoJSON: hazards, waypoints, the path and its classified spans, in the terrain's CRS.

GeoJSON proper is WGS84; planetary plans are not, so coordinates stay in the
terrain's projected CRS and the WKT travels in ``properties.crs_wkt`` (and the
legacy ``crs`` member) for GIS tools to pick up.
"""
from __future__ import annotations

import numpy as np

from ..interchange.path import span_lines


def plan_geojson(plan, terrain_record, simulation: dict | None) -> dict:
    features = []
    for h in plan.hazards:
        features.append({"type": "Feature", "geometry": {"type": "Point", "coordinates": [h.x, h.y]},
                         "properties": {"kind": "hazard", "id": h.id, "z": h.z, "radius": h.radius,
                                        "comment": h.comment, "source": h.source, "author": h.author}})
    points = [[w["x"], w["y"]] for w in plan.waypoints]
    for i, p in enumerate(points):
        features.append({"type": "Feature", "geometry": {"type": "Point", "coordinates": p},
                         "properties": {"kind": "waypoint", "index": i}})
    if len(points) >= 2:
        features.append({"type": "Feature", "geometry": {"type": "LineString", "coordinates": points},
                         "properties": {"kind": "path"}})
    if simulation and simulation.get("samples"):
        for span in span_lines(simulation["samples"], simulation["segments"]):
            coords = np.round(span["coordinates"], 4).tolist()
            features.append({"type": "Feature", "geometry": {"type": "LineString", "coordinates": coords},
                             "properties": {"kind": "span", "class": span["class"], "start_s": span["start_s"],
                                            "end_s": span["end_s"]}})
    crs = (terrain_record.info or {}).get("crs")
    return {"type": "FeatureCollection", "name": plan.name, "features": features,
            "properties": {"plan_id": plan.id, "revision": plan.revision, "terrain_id": plan.terrain_id,
                           "crs_wkt": crs},
            **({"crs": {"type": "name", "properties": {"name": crs}}} if crs else {})}
