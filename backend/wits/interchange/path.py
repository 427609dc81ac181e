"""The simulated path with its safe / risky / collision spans, as GeoJSON (terrain CRS) and KML (lon/lat).

Each span ``{start_s, end_s, class}`` of the simulation becomes one line: the
path position at ``start_s``, the samples inside, and the position at
``end_s``. KML has no projected coordinates, so it needs a terrain with a
CRS; longitude and latitude are on that CRS's own body (see :mod:`.geo`).
"""
from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import numpy as np

from ..errors import InputError
from ..jsontext import MAX_DEPTH, check_depth
from .geo import crs_member, from_lonlat, to_lonlat
from .rows import BadRows, decode

KML_NS = "http://www.opengis.net/kml/2.2"
# KML colours are aabbggrr; the same green, yellow and red as the web app's overhead view.
KML_COLOURS = {"safe": "ff40cc2e", "risky": "ff00dcff", "collision": "ff2a2aff"}
NO_CRS = "the terrain has no CRS: KML needs geographic coordinates"


def span_lines(samples, segments) -> list[dict]:
    """``[{start_s, end_s, class, coordinates (k×2)}]``, one per span, from the sample columns.

    Examples
    --------
    >>> spans = span_lines({"s": [0, 1, 2], "x": [0, 1, 2], "y": [5, 5, 5]},
    ...                    [(0, 1.5, "safe"), {"start_s": 1.5, "end_s": 2, "class": "risky"}])
    >>> spans[0]["coordinates"].tolist(), spans[1]["coordinates"].tolist()
    ([[0.0, 5.0], [1.0, 5.0], [1.5, 5.0]], [[1.5, 5.0], [2.0, 5.0]])
    """
    s, x, y = (np.asarray(samples[k], dtype=float) for k in ("s", "x", "y"))
    out = []
    for span in segments:
        a, b, cls = (span["start_s"], span["end_s"], span["class"]) if isinstance(span, dict) else span
        inside = (s > a) & (s < b)
        coords = np.vstack([[np.interp(a, s, x), np.interp(a, s, y)], np.column_stack([x[inside], y[inside]]),
                            [np.interp(b, s, x), np.interp(b, s, y)]])
        out.append({"start_s": float(a), "end_s": float(b), "class": str(cls), "coordinates": coords})
    return out


def path_geojson(samples, segments, crs: str | None = None, name: str = "path", decimals: int = 4) -> dict:
    """The spans as LineString features with ``class``, ``start_s`` and ``end_s`` properties.

    Examples
    --------
    >>> fc = path_geojson({"s": [0, 2], "x": [0, 2], "y": [0, 0]}, [(0, 2, "safe")])
    >>> fc["features"][0]["properties"], fc["features"][0]["geometry"]["coordinates"]
    ({'class': 'safe', 'start_s': 0.0, 'end_s': 2.0}, [[0.0, 0.0], [2.0, 0.0]])
    """
    features = [{"type": "Feature",
                 "geometry": {"type": "LineString", "coordinates": np.round(sp["coordinates"], decimals).tolist()},
                 "properties": {"class": sp["class"], "start_s": sp["start_s"], "end_s": sp["end_s"]}}
                for sp in span_lines(samples, segments)]
    member = crs_member(crs)
    return {"type": "FeatureCollection", "name": name, **({"crs": member} if member else {}), "features": features}


def read_path_geojson(data: bytes | str) -> list[dict]:
    """The spans back from :func:`path_geojson`: ``[{start_s, end_s, class, coordinates}]``."""
    text = decode(data, "path GeoJSON")
    bad = BadRows("path GeoJSON", text)
    check_depth(text, "file")  # before json.loads recurses (wits.jsontext)
    try:
        doc = json.loads(text)
        features = doc["features"]
        spans = [{"start_s": float(f["properties"]["start_s"]), "end_s": float(f["properties"]["end_s"]),
                  "class": str(f["properties"]["class"]),
                  "coordinates": np.asarray(f["geometry"]["coordinates"], dtype=float)} for f in features]
    except json.JSONDecodeError as exc:
        bad.add(f"not valid JSON: {exc.msg}", line=exc.lineno)
    except (KeyError, TypeError, ValueError) as exc:
        bad.add(f"not a path of spans (each feature needs class, start_s, end_s and a LineString): {exc!r}",
                path=())
    bad.check()
    return spans


def path_kml(samples, segments, crs: str | None, name: str = "path") -> str:
    """The spans as KML: one styled Placemark with a LineString per span, in longitude/latitude.

    Raises :class:`~wits.InputError` for a terrain without a CRS (local metres
    have no place on a globe).

    Examples
    --------
    >>> kml = path_kml({"s": [0, 10], "x": [500000, 500000], "y": [0, 10]}, [(0, 10, "safe")], "EPSG:32611")
    >>> "<coordinates>-117.000000000,0.000000000 -117.000000000,0.000090473</coordinates>" in kml
    True
    """
    if not crs:
        raise InputError(NO_CRS, field="crs")
    ET.register_namespace("", KML_NS)
    q = lambda tag: f"{{{KML_NS}}}{tag}"  # noqa: E731
    root = ET.Element(q("kml"))
    doc = ET.SubElement(root, q("Document"))
    ET.SubElement(doc, q("name")).text = name
    ET.SubElement(doc, q("description")).text = (
        "Simulated drive: spans classified safe / risky / collision. Longitude and latitude on the body and "
        "datum of the terrain's CRS.")
    for cls, colour in KML_COLOURS.items():
        line = ET.SubElement(ET.SubElement(doc, q("Style"), id=cls), q("LineStyle"))
        ET.SubElement(line, q("color")).text = colour
        ET.SubElement(line, q("width")).text = "4"
    for span in span_lines(samples, segments):
        lon, lat = to_lonlat(crs, span["coordinates"][:, 0], span["coordinates"][:, 1])
        mark = ET.SubElement(doc, q("Placemark"))
        ET.SubElement(mark, q("name")).text = f"{span['class']} {span['start_s']:.2f}–{span['end_s']:.2f} m"
        ET.SubElement(mark, q("styleUrl")).text = f"#{span['class']}"
        data = ET.SubElement(mark, q("ExtendedData"))
        for key in ("class", "start_s", "end_s"):
            ET.SubElement(ET.SubElement(data, q("Data"), name=key), q("value")).text = str(span[key])
        line = ET.SubElement(mark, q("LineString"))
        ET.SubElement(line, q("tessellate")).text = "1"
        ET.SubElement(line, q("coordinates")).text = " ".join(f"{a:.9f},{b:.9f}" for a, b in zip(lon, lat))
    ET.indent(root, space=" ")
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def _bounded_xml(data: bytes | str, max_depth: int = MAX_DEPTH) -> ET.Element:
    """The XML tree of ``data``, refused (InputError on ``file``) with a DTD, so with entities of its own
    (KML has neither), or nested deeper than ``max_depth``, found while parsing in steps.

    >>> _bounded_xml("<a>" * 80 + "</a>" * 80)
    Traceback (most recent call last):
    ...
    wits.errors.InputError: file: is nested over 64 deep; at most 64 levels of elements are accepted
    """
    raw = data.encode() if isinstance(data, str) else data
    if b"<!DOCTYPE" in raw or b"<!ENTITY" in raw:
        raise InputError("has a DTD (<!DOCTYPE or <!ENTITY); KML needs none", field="file", code="invalid_input")
    parser = ET.XMLPullParser(events=("start", "end"))
    depth, root = 0, None
    for at in range(0, max(len(raw), 1), 1 << 16):
        parser.feed(raw[at:at + (1 << 16)])
        for event, element in parser.read_events():
            root = element if root is None else root
            depth += 1 if event == "start" else -1
            if depth > max_depth:
                raise InputError(f"is nested over {max_depth} deep; at most {max_depth} levels of elements are "
                                 "accepted", field="file", code="too_deep")
    parser.close()
    for _event, element in parser.read_events():
        root = element if root is None else root
    if root is None:  # (close() has raised for that already)
        error = ET.ParseError("no element found")
        error.position = (1, 0)
        raise error
    return root


def read_path_kml(data: bytes | str, crs: str | None = None) -> list[dict]:
    """The spans back from :func:`path_kml`; coordinates in lon/lat, or in ``crs`` when given."""
    ns = {"k": KML_NS}
    try:
        root = _bounded_xml(data)
    except ET.ParseError as exc:
        bad = BadRows("path KML")
        bad.add(f"not valid XML: {exc}", line=exc.position[0])
        bad.check()
    spans = []
    for mark in root.iterfind(".//k:Placemark", ns):
        values = {d.get("name"): d.findtext("k:value", namespaces=ns) for d in mark.iterfind(".//k:Data", ns)}
        text = mark.findtext(".//k:LineString/k:coordinates", default="", namespaces=ns)
        lonlat = np.array([[float(v) for v in p.split(",")[:2]] for p in text.split()], dtype=float).reshape(-1, 2)
        coords = np.column_stack(from_lonlat(crs, lonlat[:, 0], lonlat[:, 1])) if crs else lonlat
        spans.append({"start_s": float(values["start_s"]), "end_s": float(values["end_s"]),
                      "class": values["class"], "coordinates": coords})
    return spans
