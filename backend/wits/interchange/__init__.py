"""Import and export: plan files, hazards and waypoints (CSV, GeoJSON), poses (CSV), the path (GeoJSON, KML).

Pure functions of plain data (dicts, column arrays); no HTTP, no SQL. Readers
check every row and raise one :class:`~wits.errors.ImportRowsError` that lists
all bad rows with their lines, so a bad file is imported not at all.
Formats, CRS notes and examples: ``docs/interchange.md``.
"""
from .path import path_geojson, path_kml, read_path_geojson, read_path_kml, span_lines
from .plan_file import PlanDocument, plan_document, read_plan_json
from .points import hazards_csv, hazards_geojson, read_csv, read_geojson, waypoints_csv, waypoints_geojson
from .poses import poses_csv, read_poses_csv

__all__ = ["PlanDocument", "plan_document", "read_plan_json", "hazards_csv", "hazards_geojson", "waypoints_csv",
           "waypoints_geojson", "read_csv", "read_geojson", "read_points", "poses_csv", "read_poses_csv",
           "path_geojson", "read_path_geojson", "path_kml", "read_path_kml", "span_lines", "format_of"]


def format_of(filename: str | None, content_type: str | None, data: bytes) -> str:
    """``"csv"`` or ``"geojson"`` for an uploaded file: by its name, else its type, else its first character.

    Examples
    --------
    >>> format_of("rocks.CSV", None, b""), format_of(None, "application/geo+json", b""), format_of("", "", b" {")
    ('csv', 'geojson', 'geojson')
    """
    name = (filename or "").lower()
    if name.endswith(".csv"):
        return "csv"
    if name.endswith((".geojson", ".json")):
        return "geojson"
    kind = (content_type or "").split(";")[0].strip().lower()
    if kind in ("text/csv", "application/csv"):
        return "csv"
    if kind in ("application/geo+json", "application/json"):
        return "geojson"
    return "geojson" if data.lstrip()[:1] == b"{" else "csv"


def read_points(data: bytes, kind: str, filename: str | None = None, content_type: str | None = None,
                bounds=None, crs: str | None = None) -> list[dict]:
    """Hazards or waypoints (``kind``) from an uploaded CSV or GeoJSON file.

    Examples
    --------
    >>> read_points(b"x,y\\n1,2\\n", "waypoints", "path.csv")
    [{'x': 1.0, 'y': 2.0}]
    """
    what = f"{kind} file {filename}" if filename else None
    if format_of(filename, content_type, data) == "csv":
        return read_csv(data, kind, bounds, what=what)
    return read_geojson(data, kind, bounds, crs, what=what)
