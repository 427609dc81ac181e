"""Every bad row of an imported file, collected so that one error lists them all and nothing is imported.

A row is located by its file line (CSV: the header is line 1) or, in JSON, by
the path of the offending value (``features[3].properties.radius``), turned
into the line that value starts on only when there is something to report.
"""
from __future__ import annotations

import math
from collections.abc import Mapping

from ..errors import ImportRowsError, InputError
from ..validation import MAX_COORDINATE
from .jsonlines import value_lines

MAX_FILE_BYTES = 50 * 1024 * 1024
MAX_HAZARDS = 100_000
MAX_WAYPOINTS = 10_000
MAX_REPORTED = 1000  # the error lists this many rows and counts the rest
MAX_COMMENT = 2000
SOURCES = ("manual", "auto")


class BadRows:
    """Collects ``{"line", "message"[, "field", "feature"]}`` entries; :meth:`check` raises them all at once.

    Examples
    --------
    >>> bad = BadRows("hazards.csv")
    >>> bad.add("radius must be > 0", line=3, field="radius")
    >>> try:
    ...     bad.check()
    ... except ImportRowsError as exc:
    ...     print(exc.message, exc.rows)
    hazards.csv: 1 bad row; nothing was imported [{'line': 3, 'message': 'radius must be > 0', 'field': 'radius'}]
    """

    def __init__(self, what: str, text: str | None = None, field: str = "file"):
        self.what, self.text, self.field = what, text, field
        self.rows: list[dict] = []
        self._paths: list[tuple | None] = []

    def add(self, message: str, *, line: int | None = None, path: tuple | None = None, field: str | None = None,
            feature: int | None = None) -> None:
        row = {"line": line, "message": message}
        if field:
            row["field"] = field
        if feature is not None:
            row["feature"] = feature
        self.rows.append(row)
        self._paths.append(path)

    def __bool__(self) -> bool:
        return bool(self.rows)

    def check(self) -> None:
        """Raise :class:`~wits.errors.ImportRowsError` if any row was added."""
        if not self.rows:
            return
        if self.text is not None and any(p is not None for p in self._paths):
            lines = value_lines(self.text)
            for row, path in zip(self.rows, self._paths):
                if path is not None and row["line"] is None:
                    row["line"] = _line_of(lines, path)
        n = len(self.rows)
        more = f" (the first {MAX_REPORTED} are listed)" if n > MAX_REPORTED else ""
        raise ImportRowsError(f"{self.what}: {n} bad row{'s' if n != 1 else ''}; nothing was imported{more}",
                              rows=self.rows[:MAX_REPORTED], field=self.field)


def _line_of(lines: dict[tuple, int], path: tuple) -> int | None:
    for k in range(len(path), -1, -1):  # the deepest part of the path the file has
        if path[:k] in lines:
            return lines[path[:k]]
    return None


def decode(data: bytes | str, what: str) -> str:
    """The text of an uploaded file (UTF-8, an Excel byte-order mark dropped), within the size limit."""
    if isinstance(data, str):
        text = data
    else:
        if len(data) > MAX_FILE_BYTES:
            raise InputError(f"{what} is over {MAX_FILE_BYTES // 2**20} MiB", field="file")
        try:
            text = data.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            bad = BadRows(what)
            bad.add(f"not UTF-8 text (byte {exc.start} of the file)", line=data[:exc.start].count(b"\n") + 1)
            bad.check()
    if len(text) > MAX_FILE_BYTES:
        raise InputError(f"{what} is over {MAX_FILE_BYTES // 2**20} MiB", field="file")
    return text


def number(value, name: str, problems: list, *, required: bool = True) -> float | None:
    """``value`` (a CSV cell or a JSON value) as a finite float; a problem is appended otherwise."""
    if value is None or (isinstance(value, str) and not value.strip()):
        if required:
            problems.append((name, f"{name} is missing"))
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        problems.append((name, f"{name} must be a number, got {value!r}"))
        return None
    try:
        out = float(value)
    except (ValueError, OverflowError):
        problems.append((name, f"{name} must be a number, got {value!r}"))
        return None
    if not math.isfinite(out) or abs(out) > MAX_COORDINATE:
        problems.append((name, f"{name} must be finite and within ±{MAX_COORDINATE:g}, got {value!r}"))
        return None
    return out


def inside(x: float, y: float, bounds, problems: list) -> None:
    """A problem unless ``(x, y)`` lies within ``bounds = (x_min, y_min, x_max, y_max)``."""
    if bounds is None:
        return
    x0, y0, x1, y1 = bounds
    if not (x0 <= x <= x1 and y0 <= y <= y1):
        problems.append(("x", f"({x:g}, {y:g}) is outside the terrain ({x0:g}..{x1:g}, {y0:g}..{y1:g})"))


def hazard_from(values: Mapping, bounds, problems: list) -> dict | None:
    """A hazard ``{x, y, z, radius, comment, source}`` from raw values, or None with the problems appended.

    Examples
    --------
    >>> problems = []
    >>> hazard_from({"x": "1", "y": "2", "radius": "0.5"}, None, problems)
    {'x': 1.0, 'y': 2.0, 'z': None, 'radius': 0.5, 'comment': '', 'source': 'manual'}
    >>> hazard_from({"x": "1", "y": "2", "radius": "-1"}, None, problems), problems
    (None, [('radius', 'radius must be > 0, got -1.0')])
    """
    before = len(problems)
    x, y = number(values.get("x"), "x", problems), number(values.get("y"), "y", problems)
    z = number(values.get("z"), "z", problems, required=False)
    radius = number(values.get("radius"), "radius", problems)
    if radius is not None and not 0 < radius <= 1e6:
        problems.append(("radius", f"radius must be > 0, got {radius!r}" if radius <= 0 else
                         f"radius must be at most 1e+06 m, got {radius!r}"))
    comment = values.get("comment")
    comment = "" if comment is None else comment
    if not isinstance(comment, str):
        problems.append(("comment", f"comment must be text, got {comment!r}"))
    elif len(comment) > MAX_COMMENT:
        problems.append(("comment", f"comment is longer than {MAX_COMMENT} characters"))
    source = values.get("source")
    source = "manual" if source is None or source == "" else source
    if source not in SOURCES:
        problems.append(("source", f"source must be one of {', '.join(SOURCES)}, got {source!r}"))
    if x is not None and y is not None:
        inside(x, y, bounds, problems)
    if len(problems) > before:
        return None
    return {"x": x, "y": y, "z": z, "radius": radius, "comment": comment, "source": source}


def waypoint_from(values: Mapping, bounds, problems: list) -> dict | None:
    """A waypoint ``{x, y}`` from raw values, or None with the problems appended.

    Examples
    --------
    >>> waypoint_from({"x": "3.5", "y": 4}, (0, 0, 10, 10), [])
    {'x': 3.5, 'y': 4.0}
    """
    before = len(problems)
    x, y = number(values.get("x"), "x", problems), number(values.get("y"), "y", problems)
    if x is not None and y is not None:
        inside(x, y, bounds, problems)
    return None if len(problems) > before else {"x": x, "y": y}
