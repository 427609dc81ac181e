"""Every failure as ``{"error": {"code", "message", "field"}}`` with a 4xx status; never a traceback."""
from __future__ import annotations

import logging
import re

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

from .. import errors as e

log = logging.getLogger("wits.api")

STATUS = [  # most specific first
    (e.RevisionRequired, 428), (e.ConflictError, 409), (e.AlreadyExistsError, 409), (e.NotReadyError, 409), (e.NotFoundError, 404), (e.AuthError, 401),
    (e.ForbiddenError, 403), (e.RateLimitedError, 429), (e.InputError, 422), (e.TerrainError, 422),
    (e.WitsError, 400),
]


def body(code: str, message: str, field: str | None = None, **extra) -> dict:
    error = {"code": code, "message": message}
    if field:
        error["field"] = field
    error.update(extra)
    return {"error": error}


def as_spelled(loc: list, body) -> list:
    """A body error's location as the request spelled it: the steps pydantic adds that are no key or
    index of the body (the tag of a tagged union, ``synthetic_terrain`` of a job) left out. The last
    step stays: a missing field is not in the body either.

    Examples
    --------
    >>> as_spelled(["synthetic_terrain", "cell_size"], {"kind": "synthetic_terrain", "cell_size": 0.2})
    ['cell_size']
    >>> as_spelled(["waypoints", 1, "x"], {"waypoints": [{"x": 1}, {"x": "a"}]})
    ['waypoints', 1, 'x']
    >>> as_spelled(["detect", "plan_id"], {"kind": "detect"})
    ['plan_id']
    """
    kept, here = [], body
    for i, step in enumerate(loc):
        if isinstance(here, dict) and step in here:
            here = here[step]
        elif isinstance(here, list) and isinstance(step, int) and 0 <= step < len(here):
            here = here[step]
        elif i < len(loc) - 1 and isinstance(here, (dict, list)):
            continue  # not in the body: a step of the model's own (a union's tag), not of the request
        else:
            here = None
        kept.append(step)
    return kept


def install(app: FastAPI) -> None:
    @app.exception_handler(e.WitsError)
    async def _wits(_request: Request, exc: e.WitsError):
        status = next(code for cls, code in STATUS if isinstance(exc, cls))
        extra = {"current_revision": exc.current_revision} if isinstance(exc, e.ConflictError) else {}
        if isinstance(exc, e.EditConflict):
            extra.update(exc.details())
        if isinstance(exc, e.StatusConflict):
            extra["plan_status"] = exc.plan_status
        if isinstance(exc, e.ImportRowsError):
            extra["rows"] = exc.rows
        headers = {"WWW-Authenticate": "Bearer"} if status == 401 else None
        if isinstance(exc, e.RateLimitedError):
            extra["retry_after"] = exc.retry_after
            headers = {"Retry-After": str(exc.retry_after)}
        return JSONResponse(body(exc.code, exc.message, exc.field, **extra), status_code=status, headers=headers)

    @app.exception_handler(RequestValidationError)
    async def _validation(_request: Request, exc: RequestValidationError):
        err = exc.errors()[0]
        loc = list(err.get("loc", ()))
        if loc[:1] == ["body"]:
            loc = ["body", *as_spelled(loc[1:], exc.body)]
        loc = [str(p) for p in loc if p not in ("body", "query", "path", "header")]
        cause = (err.get("ctx") or {}).get("error")
        if isinstance(cause, e.WitsError) and cause.field:  # a model's rule over several fields names the one
            loc.append(cause.field)
        if err.get("type") in ("union_tag_invalid", "union_tag_not_found"):  # which kind of thing: the tag names it
            loc.append(str((err.get("ctx") or {}).get("discriminator", "kind")).strip("'"))
        if err.get("type") == "json_invalid":
            return JSONResponse(body("invalid_json", "the request body is not valid JSON", "body"), 400)
        message = err.get("msg", "invalid input").removeprefix("Value error, ")
        return JSONResponse(body("invalid_input", message, ".".join(loc) or "body"), status_code=422)

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException):
        status, message, headers = exc.status_code, str(exc.detail), exc.headers
        allowed = _methods_at(request)
        if status in (404, 405) and allowed:  # an API path: never the answer of the web app mounted at /
            if request.method not in allowed:  # 405, and Allow (RFC 9110) names every method of the path
                status, message, headers = 405, f"{request.method} is not allowed here", {"Allow": ", ".join(allowed)}
            else:  # no route took it: an id that is not a number names nothing
                status, message, headers = 404, "no such resource", None
        code = {404: "not_found", 405: "method_not_allowed", 413: "too_large"}.get(status, "http_error")
        return JSONResponse(body(code, message), status_code=status, headers=headers)

    @app.exception_handler(Exception)
    async def _unexpected(request: Request, exc: Exception):
        log.exception("unexpected error on %s %s", request.method, request.url.path)
        return JSONResponse(body("internal", "internal error; it has been logged"), status_code=500)


def _methods_at(request: Request) -> list[str]:
    """The methods the API documents at the request's path (none: not an API path).

    A concrete path wins over a template (OpenAPI's rule): /api/plans/import is not /api/plans/{plan_id}.
    """
    table = getattr(request.app.state, "methods_by_path", None)
    if table is None:  # path templates as patterns, once: "/api/plans/{plan_id}" -> "/api/plans/[^/]+"
        table = request.app.state.methods_by_path = [
            (re.compile(re.sub(r"\\\{[^/]*?\\\}", "[^/]+", re.escape(path)) + "$"), path.count("{"),
             {m.upper() for m in operations}) for path, operations in request.app.openapi()["paths"].items()]
    found = [(params, methods) for pattern, params, methods in table if pattern.match(request.scope["path"])]
    fewest = min((params for params, _ in found), default=0)
    return sorted({m for params, methods in found if params == fewest for m in methods})
