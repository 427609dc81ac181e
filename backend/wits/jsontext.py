"""JSON from outside, parsed within bounds: a nesting depth checked before the parser recurses.

Python's :func:`json.loads` recurses once per nested array or object; text nested a few thousand deep
raises :class:`RecursionError` (a 500 in a web server, a dropped connection in a thread) and far
before that costs stack and time. :func:`check_depth` measures the depth first, on the text alone
(strings taken out, brackets counted), and refuses deeper text with an :class:`~wits.InputError`
naming the field. Every JSON request body (api/limits.py) and every imported JSON file
(interchange/) is checked with it before it is parsed.
"""
from __future__ import annotations

import re

import numpy as np

from .errors import InputError

MAX_DEPTH = 64  # arrays and objects inside each other; the deepest wits document (GeoJSON) needs 5
# Unrolled ("normal* (special normal*)*"): 2.5 times faster than an alternation on long bodies.
_STRINGS = re.compile(rb'"[^"\\]*(?:\\.[^"\\]*)*"', re.DOTALL)


def nesting_depth(text: str | bytes) -> int:
    """The deepest nesting of arrays and objects in JSON ``text`` (0 for a scalar).

    Brackets inside strings do not count. The text need not be valid JSON: an unbalanced one still
    gets the depth of its deepest opening.

    Examples
    --------
    >>> nesting_depth('{"a": [1, [2, "]]]"]]}')
    3
    >>> nesting_depth("42")
    0
    """
    raw = _bytes(text)
    brackets = np.frombuffer(_STRINGS.sub(b"", raw), dtype=np.uint8)
    opens = (brackets == ord("[")) | (brackets == ord("{"))
    closes = (brackets == ord("]")) | (brackets == ord("}"))
    if not opens.any():
        return 0
    level = np.cumsum(opens.astype(np.int32) - closes.astype(np.int32))
    return int(level.max())


def check_depth(text: str | bytes, field: str, max_depth: int = MAX_DEPTH) -> None:
    """Raise :class:`~wits.InputError` naming ``field`` when ``text`` nests deeper than ``max_depth``.

    Examples
    --------
    >>> check_depth("[[[]]]", "body", max_depth=2)
    Traceback (most recent call last):
    ...
    wits.errors.InputError: body: is nested 3 deep; at most 2 levels of arrays and objects are accepted
    """
    raw = _bytes(text)
    if raw.count(b"[") + raw.count(b"{") <= max_depth:  # cannot nest deeper than it has brackets
        return
    depth = nesting_depth(raw)
    if depth > max_depth:
        raise InputError(f"is nested {depth} deep; at most {max_depth} levels of arrays and objects are accepted",
                         field=field, code="too_deep")


def _bytes(text: str | bytes) -> bytes:
    return text.encode("utf-8", "surrogatepass") if isinstance(text, str) else text
