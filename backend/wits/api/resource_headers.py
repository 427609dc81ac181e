"""Headers that name resources: ``Location`` on a creation, ``ETag`` (a version) on a versioned read,
and the 304 of a read whose ``If-None-Match`` names the ETag it would answer.

Scripts then read back (or link to) what they made without assembling the path from the body, as
HTTP intends (RFC 9110 §10.2.2). Documented on each route through :data:`LOCATED`.
"""
from __future__ import annotations

from fastapi import Request, Response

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


# Reads of a plan's versioned state name the version they show, as If-Match takes it back.
VERSIONED = {200: {"headers": {"ETag": {"description": 'the version read, as "v<version>": one hazard\'s or the '
                                                       "waypoints' own version, else the plan revision read. Send "
                                                       "it back as If-Match to change what was read: refused only "
                                                       "if that changed since",
                                        "schema": {"type": "string"}}}}}


def tagged(response: Response, version: int) -> None:
    """Set ``ETag`` to a version (a strong tag; the form If-Match takes back: docs/design.md §8.1).

    Examples
    --------
    >>> r = Response()
    >>> tagged(r, 12); r.headers["etag"]
    '"v12"'
    """
    response.headers["ETag"] = f'"v{int(version)}"'


def not_modified(request: Request, etag: str) -> bool:
    """Whether the request's ``If-None-Match`` names ``etag`` (one of a list; RFC 9110 §13.1.2): the
    client has it, and a 304 with its cache headers answers.

    Examples
    --------
    >>> from starlette.requests import Request
    >>> ask = lambda value: Request({"type": "http", "headers": [(b"if-none-match", value.encode())]})
    >>> not_modified(ask('"a", "b"'), '"b"'), not_modified(ask('"a"'), '"b"')
    (True, False)
    """
    return etag in {t.strip() for t in request.headers.get("if-none-match", "").split(",")}
