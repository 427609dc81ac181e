"""What a column can hold: an integer beyond 32 bits names no row, and no text holds a NUL character.

Both arrive from outside (a path id, an If-Match revision, a comment in an imported file); left to the
drivers they are an OverflowError (SQLite) or a DataError (PostgreSQL's text cannot hold NUL), a 500.
"""
from __future__ import annotations

import re

from ..errors import InputError

_BIND_SUFFIX = re.compile(r"(__\d+|_\d+)$")  # SQLAlchemy's bind names: username_1, comment__3


def storable(value: int) -> bool:
    """Whether an integer fits the id and revision columns: Integer, 32 bits on PostgreSQL (SQLite's are
    wider, but the same request should get the same answer on both).

    Examples
    --------
    >>> storable(2**31 - 1), storable(2**31), storable(-2**31)
    (True, False, True)
    """
    return -2**31 <= value < 2**31


def refuse_nul(_conn, _cursor, _statement, parameters, context, _executemany) -> None:
    """``before_cursor_execute`` listener: a text parameter with a NUL character is an InputError naming it.

    On every backend alike, though SQLite could store it: the same request gets the same answer.
    """
    names = list(getattr(context.compiled, "positiontup", None) or []) if context is not None else []
    # Rows, whatever the flag says: a many-rows INSERT with RETURNING arrives as one flat row.
    many = isinstance(parameters, (list, tuple)) and parameters and isinstance(parameters[0], (list, tuple, dict))
    for row in (parameters if many else [parameters]):
        # Positional (SQLite): many rows in one statement repeat the compiled names in order.
        pairs = row.items() if isinstance(row, dict) else \
            ((names[i % len(names)] if names else str(i), value) for i, value in enumerate(row))
        for name, value in pairs:
            if isinstance(value, str) and "\x00" in value:
                raise InputError("must not contain NUL characters", field=_BIND_SUFFIX.sub("", str(name)))
