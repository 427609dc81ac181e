"""Telemetry as text: CSV (a header of column names, one row per sample) and JSON lines (one flat
object per sample), read and written (docs/telemetry.md).

Both are hostile input (docs/security.md): the size is checked before anything is decoded, the rows
are counted before they are parsed, a JSON line is checked for nesting before :func:`json.loads`
recurses, and every bad cell is reported with its line (``ImportRowsError.rows``; the error's
``field`` names the first, e.g. ``line 17: x``). Unknown columns are refused, not ignored: a
misspelt ``roll`` would otherwise vanish without a word. Nothing is returned from a bad file.
"""
from __future__ import annotations

import csv
import io
import json
import math

import numpy as np

from ..errors import ImportRowsError, InputError
from ..jsontext import check_depth
from .columns import COLUMNS, MAX_ROWS, REQUIRED, Telemetry

MAX_BYTES = 128 * 1024 * 1024  # a file or a request body of telemetry; a one-hour 10 Hz CSV is 5-10 MB
MAX_REPORTED = 1000  # bad cells listed in one error (the rest counted)
_KNOWN = frozenset(COLUMNS)


def _text(data: bytes | str, what: str, max_bytes: int) -> str:
    if len(data) > max_bytes:
        raise InputError(f"{what} is {len(data):,} bytes, over the limit of {max_bytes:,} bytes", field="file")
    if isinstance(data, str):
        return data
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise _bad(what, [{"line": line, "message": f"not UTF-8 text (byte {exc.start} of the file)"}]) from None


def _bad(what: str, rows: list[dict]) -> ImportRowsError:
    rows = sorted(rows, key=lambda r: (r["line"], r.get("field", "")))
    first = rows[0]
    field = f"line {first['line']}" + (f": {first['field']}" if first.get("field") else "")
    more = f" (the first {MAX_REPORTED} are listed)" if len(rows) > MAX_REPORTED else ""
    return ImportRowsError(f"{what}: {len(rows)} bad value{'s' if len(rows) != 1 else ''}, the first at {field}: "
                           f"{first['message']}; nothing was imported{more}", rows=rows[:MAX_REPORTED], field=field)


def _cell(text: str, name: str) -> tuple[float | None, str | None]:
    """A CSV cell as a float (NaN when empty, for an optional column), or the problem with it."""
    if not text.strip():
        return (None, f"{name} is missing") if name in REQUIRED else (math.nan, None)
    try:
        value = float(text)
    except ValueError:
        return None, f"{name} must be a number, got {text[:40]!r}"
    if math.isinf(value) or (math.isnan(value) and name in REQUIRED):
        return None, f"{name} must be finite, got {text[:40]!r}"
    return value, None


def _column(cells: list[str], name: str, lines, problems: list) -> np.ndarray:
    try:  # the common case in one call; the cells one by one only to say which is wrong
        a = np.array(cells, dtype=np.float64)
        if np.isfinite(a).all():
            return a
    except ValueError:
        pass
    out = np.empty(len(cells))
    for i, text in enumerate(cells):
        value, problem = _cell(text, name)
        if problem:
            problems.append({"line": lines()[i], "field": name, "message": problem})
        else:
            out[i] = value
    return out


def _csv_lines(text: str) -> list[int]:
    """The file line of each data row (after the header, blank lines skipped): only when reporting."""
    reader = csv.reader(io.StringIO(text, newline=""))
    out, header = [], False
    for row in reader:
        if row:
            if header:
                out.append(reader.line_num)
            header = True
    return out


def read_csv(data: bytes | str, *, max_bytes: int = MAX_BYTES, max_rows: int = MAX_ROWS) -> Telemetry:
    """Telemetry from CSV text: a header of column names (docs/telemetry.md), one row per sample.

    An empty cell is NaN in an optional column and missing in a required one.

    Examples
    --------
    >>> tel = read_csv("t_s,x,y,heading_deg,z\\n0,1,2,90,\\n0.1,1.5,2,90,0.9\\n")
    >>> tel["x"].tolist(), tel["z"].tolist()
    ([1.0, 1.5], [nan, 0.9])
    >>> read_csv("t_s,x,y,heading_deg\\n0,1,2,90\\n0.1,one,2,90\\n")
    Traceback (most recent call last):
    ...
    wits.errors.ImportRowsError: line 3: x: telemetry CSV: 1 bad value, the first at line 3: x: x must be a number, got 'one'; nothing was imported
    """
    what = "telemetry CSV"
    text = _text(data, what, max_bytes)
    if text.count("\n") > 2 * max_rows + 2:  # a bound before parsing (rows, and as many blank lines)
        raise InputError(f"{what} has over {max_rows:,} rows", field="file")
    try:
        rows = [r for r in csv.reader(io.StringIO(text, newline="")) if r]
    except csv.Error as exc:
        raise InputError(f"{what} cannot be read as CSV: {exc}", field="file") from None
    if not rows:
        raise InputError(f"{what} is empty: it needs a header line and at least two rows", field="file")
    header, rows = [h.strip() for h in rows[0]], rows[1:]
    if len(rows) > max_rows:
        raise InputError(f"{what} has {len(rows):,} rows, over the limit of {max_rows:,}", field="file")
    for name in header:
        if name not in _KNOWN:
            raise InputError(f"unknown column {name!r}; the columns are {', '.join(COLUMNS)} (docs/telemetry.md)",
                             field=f"line 1: {name}")
        if header.count(name) > 1:
            raise InputError(f"the column {name!r} is named twice", field=f"line 1: {name}")
    for name in REQUIRED:
        if name not in header:
            raise InputError(f"the required column {name!r} is missing from the header", field=name)
    found: list[int] | None = None

    def lines() -> list[int]:
        nonlocal found
        if found is None:
            found = _csv_lines(text)
        return found

    width = len(header)
    problems = [{"line": lines()[i], "message": f"expected {width} values, got {len(row)}"}
                for i, row in enumerate(rows) if len(row) != width] if any(len(r) != width for r in rows) else []
    if problems:
        raise _bad(what, problems)
    cells = list(zip(*rows)) if rows else [()] * width
    columns = {name: _column(list(c), name, lines, problems) for name, c in zip(header, cells)}
    if problems:
        raise _bad(what, problems)
    return Telemetry.from_columns(columns, where=lambda i: f"line {lines()[i]}", max_rows=max_rows)


def _no_constant(name: str):
    raise ValueError(f"{name} is not a number JSON allows")


_DECODER = json.JSONDecoder(parse_constant=_no_constant)  # NaN and Infinity are no JSON numbers


def read_jsonl(data: bytes | str, *, max_bytes: int = MAX_BYTES, max_rows: int = MAX_ROWS) -> Telemetry:
    """Telemetry from JSON lines: one flat object per line, ``{"t_s": 0.1, "x": …}`` (docs/telemetry.md).

    A column left out of a line, or ``null``, is NaN in that sample (refused for a required column).

    Examples
    --------
    >>> tel = read_jsonl('{"t_s": 0, "x": 1, "y": 2, "heading_deg": 90}\\n'
    ...                  '{"t_s": 0.1, "x": 1.5, "y": 2, "heading_deg": 90, "z": 0.9}\\n')
    >>> tel["z"].tolist()
    [nan, 0.9]
    """
    what = "telemetry JSON lines"
    text = _text(data, what, max_bytes)
    lines = text.split("\n")
    if len(lines) > 2 * max_rows + 1:
        raise InputError(f"{what} has over {max_rows:,} lines", field="file")
    rows, numbers, problems = [], [], []
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        if line.count("{") + line.count("[") > 1:  # only then can it nest (check_depth measures it)
            check_depth(line, f"line {number}", max_depth=1)  # a sample is one flat object
        try:
            row = _DECODER.decode(line)
        except ValueError as exc:
            problems.append({"line": number, "message": f"not JSON: {exc}"})
        else:
            if isinstance(row, dict):
                rows.append(row)
                numbers.append(number)
            else:
                problems.append({"line": number, "message": f"not a JSON object but {type(row).__name__}"})
        if len(rows) > max_rows:
            raise InputError(f"{what} has over {max_rows:,} samples", field="file")
        if len(problems) > MAX_REPORTED:
            break
    if problems:
        raise _bad(what, problems)
    if not rows:
        raise InputError(f"{what} is empty: it needs at least two samples", field="file")
    names = set().union(*rows)
    for name in sorted(names - _KNOWN):
        number = next(n for n, row in zip(numbers, rows) if name in row)
        problems.append({"line": number, "field": name,
                         "message": f"unknown column {name!r}; the columns are {', '.join(COLUMNS)}"})
    shapes = {tuple(row) for row in rows}
    if len(shapes) == 1:  # every line names the same columns in the same order (one writer): one transpose
        table = dict(zip(next(iter(shapes)), zip(*[tuple(row.values()) for row in rows])))
        values_of = lambda name: list(table[name]) if name in table else [None] * len(rows)  # noqa: E731
    else:
        values_of = lambda name: [row.get(name) for row in rows]  # noqa: E731
    columns = {name: _json_column(values_of(name), name, numbers, problems)
               for name in COLUMNS if name in names or name in REQUIRED}
    if problems:
        raise _bad(what, problems)
    return Telemetry.from_columns(columns, where=lambda i: f"line {numbers[i]}", max_rows=max_rows)


_NUMBERS, _OPTIONAL_NUMBERS = {int, float}, {int, float, type(None)}


def _json_column(values: list, name: str, numbers: list[int], problems: list) -> np.ndarray:
    """One column of JSON values as floats (None: NaN); the problem of each bad value, by its line."""
    if set(map(type, values)) <= (_NUMBERS if name in REQUIRED else _OPTIONAL_NUMBERS):  # no bool, str, ...
        try:
            a = np.array(values, dtype=np.float64)
            if not np.isinf(a).any():  # 1e400 reads as infinity
                return a
        except OverflowError:  # an integer beyond any float
            pass
    out = np.full(len(values), np.nan)
    for i, value in enumerate(values):
        if value is None:
            if name in REQUIRED:
                problems.append({"line": numbers[i], "field": name, "message": f"{name} is missing"})
            continue
        ok = not isinstance(value, bool) and isinstance(value, (int, float))
        try:
            ok = ok and math.isfinite(float(value))
        except OverflowError:
            ok = False
        if ok:
            out[i] = float(value)
        else:
            problems.append({"line": numbers[i], "field": name,
                             "message": f"{name} must be a finite number, got {json.dumps(value)[:40]}"})
    return out


def _cells(a: np.ndarray) -> list[str]:
    return ["" if v != v else repr(v) for v in a.tolist()]  # v != v: NaN


def to_csv(telemetry: Telemetry) -> str:
    """The present columns as CSV (the shortest text that reads back to the same float; NaN empty).

    Examples
    --------
    >>> tel = read_csv("t_s,x,y,heading_deg\\n0,1,2,90\\n0.1,1.5,2,90\\n")
    >>> to_csv(tel).splitlines()
    ['t_s,x,y,heading_deg', '0.0,1.0,2.0,90.0', '0.1,1.5,2.0,90.0']
    """
    names = telemetry.present()
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(names)
    writer.writerows(zip(*(_cells(telemetry[c]) for c in names)))
    return out.getvalue()


def to_jsonl(telemetry: Telemetry) -> str:
    """The present columns as JSON lines (NaN as ``null``).

    Examples
    --------
    >>> tel = read_csv("t_s,x,y,heading_deg,z\\n0,1,2,90,\\n0.1,1.5,2,90,1\\n")
    >>> to_jsonl(tel).splitlines()[0]
    '{"t_s": 0.0, "x": 1.0, "y": 2.0, "heading_deg": 90.0, "z": null}'
    """
    names = telemetry.present()
    columns = [[None if v != v else v for v in telemetry[c].tolist()] for c in names]
    return "".join(json.dumps(dict(zip(names, row))) + "\n" for row in zip(*columns))
