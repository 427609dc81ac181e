"""The OpenAPI document names every 4xx an operation can answer, each with the one error body they share.

FastAPI documents only the success and a 422 in its own ``{"detail": [...]}`` shape, which this API
never sends (api/errors.py answers ``{"error": {...}}``). A client generated from the document, or a
fuzzer checking answers against it, needs the real statuses and the real body.
"""
from __future__ import annotations

from http import HTTPStatus
from typing import Any

from fastapi import FastAPI
from pydantic import BaseModel, Field

from ..plans.payloads import PlanEvent
from .presence import MESSAGES as PRESENCE

REF = "#/components/schemas/{model}"
# Sent over the WebSocket, which OpenAPI cannot describe: documented as components (and so typed in TypeScript).
STREAMED = (PlanEvent, *PRESENCE)


class ErrorDetail(BaseModel):
    code: str = Field(description="machine-readable: not_found, stale_revision, edit_conflict, invalid_input, "
                                  "bad_rows, ...")
    message: str
    field: str | None = Field(None, description="the input that was wrong (dotted for nested fields)")
    current_revision: int | None = Field(None, description="409: the plan's revision now")
    object: str | None = Field(None, description="409 edit_conflict: what changed (hazard, waypoints, settings, "
                                                 "plan: its name and rover)")
    current: dict[str, Any] | None = Field(None, description="409 edit_conflict: that object as it is now "
                                                             "(a Hazard, a Plan, or {waypoints, version}); "
                                                             "null: it was deleted")
    current_version: int | None = Field(None, description="409 edit_conflict: its version now")
    changed_by: str | None = Field(None, description="409 edit_conflict: who changed it last")
    changed_at: str | None = Field(None, description="409 edit_conflict: when (ISO 8601)")
    rows: list[dict[str, Any]] | None = Field(None, description="422 bad_rows: a refused file's bad lines")
    retry_after: int | None = Field(None, description="429: seconds to wait (also the Retry-After header)")


class ErrorOut(BaseModel):
    """What every refused request answers."""

    error: ErrorDetail


WHY = {
    400: "the body is not valid JSON",
    401: "no valid credentials (a token, or a session cookie)",
    403: "the caller's role does not allow this (or a cookie session sent no X-CSRF-Token)",
    404: "something the request names does not exist",
    409: ("what the write changes was changed since the version it is based on (edit_conflict, with the object as "
          "it is now), or the plan since the plan revision it names (stale_revision); current_revision is the "
          "plan's now"),
    413: "the request body is over the server's limit",
    422: "invalid input; field names it",
    428: "a change must name what it is based on (If-Match: a version or the plan revision, or revision in the body)",
}


def statuses(path: str, operation: dict) -> set[int]:
    """The error statuses of one operation, from what it takes.

    Examples
    --------
    >>> delete = {"parameters": [{"name": "plan_id", "in": "path"}, {"name": "if-match", "in": "header"}]}
    >>> sorted(statuses("/api/plans/{plan_id}", delete))
    [401, 403, 404, 409, 422, 428]
    >>> sorted(statuses("/api/plans", {"requestBody": {}})), statuses("/api/health", {})
    ([400, 401, 403, 404, 413, 422], set())
    """
    if path == "/api/health":  # the one open endpoint: it takes nothing and cannot fail
        return set()
    found = {401, 403, 422}
    parameters = operation.get("parameters", [])
    body = "requestBody" in operation
    if body or any(p["in"] == "path" for p in parameters):
        found.add(404)  # a path id, or an id in the body (a plan's terrain_id)
    if body:
        found |= {400, 413}
    if any(p["in"] == "header" and p["name"].lower() == "if-match" for p in parameters):
        found |= {409, 428}
    return found


def _add(document: dict) -> None:
    components = document.setdefault("components", {})
    schemas = components.setdefault("schemas", {})
    error_schema = ErrorOut.model_json_schema(ref_template=REF)
    schemas.update(error_schema.pop("$defs", {}))
    schemas["ErrorOut"] = error_schema
    for model in STREAMED:
        schema = model.model_json_schema(ref_template=REF, mode="serialization")
        schemas.update(schema.pop("$defs", {}))
        schemas[model.__name__] = schema
    content = {"application/json": {"schema": {"$ref": REF.format(model="ErrorOut")}}}
    shared = components.setdefault("responses", {})
    for status, why in WHY.items():
        shared[_name(status)] = {"description": why, "content": content}
    for path, operations in document.get("paths", {}).items():
        for method, operation in operations.items():
            _document_if_match(method, operation)
            responses = operation.setdefault("responses", {})
            for status in statuses(path, operation):
                # FastAPI's own 422 describes a body this API never sends: replaced.
                if status == 422 or str(status) not in responses:
                    responses[str(status)] = {"$ref": f"#/components/responses/{_name(status)}"}
            for status, response in responses.items():
                if status.startswith("4") and "content" not in response and "$ref" not in response:
                    response["content"] = content  # declared by the route itself, e.g. a 429
    for unused in ("HTTPValidationError", "ValidationError"):
        schemas.pop(unused, None)


def _document_if_match(method: str, operation: dict) -> None:
    """Say where If-Match is required: a DELETE has no body to carry the revision instead, so without
    the header it is always a 428; elsewhere the header or a ``revision`` in the body will do.

    Examples
    --------
    >>> op = {"parameters": [{"name": "if-match", "in": "header", "required": False}]}
    >>> _document_if_match("delete", op); op["parameters"][0]["required"]
    True
    """
    for parameter in operation.get("parameters", []):
        if parameter["in"] == "header" and parameter["name"].lower() == "if-match":
            if method == "delete":
                parameter["required"] = True
                parameter["description"] = ('what the deletion is based on (428 without it): "v<version>", the '
                                            "version of what it deletes (refused only if that changed since), or "
                                            'the plan revision "<revision>" (refused if anything changed)')
            else:
                parameter["description"] = ('what the change is based on: "v<version>", the version of the object '
                                            "it changes, or any revision it was read at (refused only if that "
                                            'object changed since); or the plan revision "<revision>", also as '
                                            "`revision` in the body (refused if anything in the plan changed). "
                                            "428 with neither, where the change needs one")


def _name(status: int) -> str:
    """``Conflict``, ``NotFound``, ...: the reason phrase as a component name."""
    return HTTPStatus(status).phrase.title().replace(" ", "").replace("-", "")


def document_errors(app: FastAPI) -> None:
    """Make ``app.openapi()`` document the error answers (built once, like FastAPI's own)."""
    generate = app.openapi

    def openapi() -> dict:
        if app.openapi_schema is None:
            _add(generate())  # generate() caches the document in app.openapi_schema; completed in place
        return app.openapi_schema

    app.openapi = openapi
