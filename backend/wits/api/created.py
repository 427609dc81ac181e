"""``201 Created`` answers name what they made: a ``Location`` header with the new resource's URL path.

Scripts then read back (or link to) what they made without assembling the path from the body, as
HTTP intends (RFC 9110 §10.2.2). Documented on each route through :data:`LOCATED`.
"""
from __future__ import annotations

from fastapi import Response

LOCATED = {201: {"headers": {"Location": {"description": "the URL path of the new resource (GET it to read it back)",
                                          "schema": {"type": "string"}}}}}


def located(response: Response, path: str) -> None:
    """Set ``Location`` on ``response`` to ``path`` (an absolute path of this API, e.g. ``/api/plans/7``).

    Examples
    --------
    >>> r = Response()
    >>> located(r, "/api/plans/7"); r.headers["location"]
    '/api/plans/7'
    """
    response.headers["Location"] = path
