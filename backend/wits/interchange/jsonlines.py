"""The line each value of a JSON text starts on, so an import error can point into the file.

:func:`json.loads` keeps no positions; this walks text that is already known to
parse, with the standard library's own scanners, and records the line of every
object member and array item by its path.
"""
from __future__ import annotations

import bisect
import json
import re
from json.decoder import scanstring

_SPACE = re.compile(r"[ \t\n\r]*")


def value_lines(text: str) -> dict[tuple, int]:
    """``{path: line}`` for every value in ``text`` (valid JSON); the root's path is ``()``.

    Examples
    --------
    >>> lines = value_lines('{"features": [\\n  {"x": 1},\\n  {"x": 2}\\n]}')
    >>> lines[("features", 1)], lines[("features", 1, "x")], lines[()]
    (3, 3, 1)
    """
    newlines = [m.start() for m in re.finditer("\n", text)]
    decoder = json.JSONDecoder()
    lines: dict[tuple, int] = {}

    def skip(pos: int) -> int:
        return _SPACE.match(text, pos).end()

    def walk(pos: int, path: tuple) -> int:
        pos = skip(pos)
        lines[path] = bisect.bisect_left(newlines, pos) + 1
        if text[pos] == "{":
            return members(pos, path)
        if text[pos] == "[":
            return items(pos, path)
        return decoder.raw_decode(text, pos)[1]

    def members(pos: int, path: tuple) -> int:
        pos = skip(pos + 1)
        while text[pos] != "}":
            key, pos = scanstring(text, pos + 1)
            pos = walk(skip(pos) + 1, path + (key,))  # past the ':'
            pos = skip(pos)
            if text[pos] == ",":
                pos = skip(pos + 1)
        return pos + 1

    def items(pos: int, path: tuple) -> int:
        pos, index = skip(pos + 1), 0
        while text[pos] != "]":
            pos = skip(walk(pos, path + (index,)))
            index += 1
            if text[pos] == ",":
                pos = skip(pos + 1)
        return pos + 1

    walk(0, ())
    return lines


def dotted(path: tuple) -> str:
    """``("features", 3, "properties", "radius")`` as ``features[3].properties.radius``.

    Examples
    --------
    >>> dotted(("features", 3, "properties", "radius"))
    'features[3].properties.radius'
    """
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out
