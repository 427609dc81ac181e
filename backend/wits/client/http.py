"""The client's transport: one httpx session, the token, and the API's errors as wits exceptions.

The server answers every failure with ``{"error": {"code", "message", "field"}}``
and a 4xx status (docs/service.md); :func:`error_from` turns that into the
same :class:`~wits.WitsError` subclass the server raised, with its ``field``.
"""
from __future__ import annotations

import numbers
import os
from typing import Any

import httpx

from ..errors import (AlreadyExistsError, AuthError, ConflictError, ConnectionFailed, EditConflict, ForbiddenError,
                      GeometryError, ImportRowsError, InputError, NotFoundError, NotReadyError, RevisionRequired, ServerError,
                      StatusConflict, TerrainError, WitsError)

DEFAULT_URL = "http://127.0.0.1:8000"

# A code names the exact class; the status is the fallback for codes this client does not know.
_BY_CODE = {"invalid_geometry": GeometryError, "invalid_terrain": TerrainError, "revision_required": RevisionRequired,
            "exists": AlreadyExistsError, "not_ready": NotReadyError}
_BY_STATUS = {400: InputError, 401: AuthError, 403: ForbiddenError, 404: NotFoundError, 405: NotFoundError,
              413: InputError, 422: InputError, 428: RevisionRequired}


def error_from(response: httpx.Response) -> WitsError:
    """The wits exception for an error answer; ``.status`` is the HTTP status.

    Examples
    --------
    >>> r = httpx.Response(409, json={"error": {"code": "stale_revision", "message": "stale",
    ...                                         "field": "revision", "current_revision": 7}})
    >>> exc = error_from(r)
    >>> type(exc).__name__, exc.current_revision, exc.field, exc.status
    ('ConflictError', 7, 'revision', 409)
    """
    try:
        error = response.json()["error"]
        code, message, field = error.get("code"), str(error["message"]), error.get("field")
    except (ValueError, KeyError, TypeError):
        text = response.text.strip().splitlines()[0][:200] if response.text.strip() else "no body"
        exc = ServerError(f"HTTP {response.status_code} from {response.request.url}: {text}")
        exc.status = response.status_code
        return exc
    if code == "edit_conflict":
        exc = EditConflict(message, current_revision=error.get("current_revision"), what=error.get("object"),
                           current=error.get("current"), current_version=error.get("current_version"),
                           changed_by=error.get("changed_by"), changed_at=error.get("changed_at"),
                           field=field or "If-Match")
    elif code == "wrong_status":
        exc = StatusConflict(message, current_revision=error.get("current_revision"), plan_status=error.get("plan_status"),
                             field=field or "status")
    elif code == "stale_revision" or (response.status_code == 409 and code not in _BY_CODE):
        exc = ConflictError(message, current_revision=error.get("current_revision"), field=field or "revision")
    elif code == "bad_rows":
        exc = ImportRowsError(message, rows=list(error.get("rows") or []), field=field)
    else:
        cls = _BY_CODE.get(code) or _BY_STATUS.get(response.status_code, ServerError)
        exc = cls(message, field=field)
    exc.code = code or exc.code
    exc.status = response.status_code
    return exc


class Transport:
    """An httpx session against one server, authenticated with a bearer token.

    Parameters
    ----------
    url : str, optional
        The server, e.g. ``"http://127.0.0.1:8000"``; default ``$WITS_URL`` or that.
    token : str, optional
        An API token (``wits`` web app → tokens, or ``POST /api/me/tokens``); default ``$WITS_TOKEN``.
    timeout : float
        Seconds to wait for a connection and for each answer.
    """

    def __init__(self, url: str | None = None, token: str | None = None, *, timeout: float = 30):
        self.url = (url or os.environ.get("WITS_URL") or DEFAULT_URL).rstrip("/")
        self.token = token if token is not None else os.environ.get("WITS_TOKEN")
        self.timeout = timeout
        headers = {"Authorization": f"Bearer {self.token}"} if self.token else {}
        try:
            self._http = httpx.Client(base_url=self.url, headers=headers, timeout=timeout)
        except httpx.InvalidURL as exc:
            raise InputError(f"not a server address: {exc}", field="url") from None

    def request(self, method: str, path: str, *, revision: int | None = None, version: int | None = None,
                **kwargs) -> httpx.Response:
        """Send one request; a 4xx/5xx answer raises its wits exception, a network failure ConnectionFailed.

        ``version`` is sent as ``If-Match: "v<version>"`` (refused only if what the write changes changed
        since), else ``revision`` as ``If-Match: "<revision>"`` (refused if anything in the plan changed).
        """
        headers = dict(kwargs.pop("headers", None) or {})
        if version is not None:
            headers["If-Match"] = f'"v{version}"'
        elif revision is not None:
            headers["If-Match"] = f'"{revision}"'
        try:
            response = self._http.request(method, path, headers=headers, **kwargs)
        except httpx.TimeoutException:
            raise ConnectionFailed(f"no answer from {self.url} within {self.timeout:g} s", field="url") from None
        except httpx.TransportError as exc:
            raise ConnectionFailed(f"cannot reach {self.url}: {exc}", field="url") from None
        if response.status_code >= 400:
            raise error_from(response)
        return response

    def json(self, method: str, path: str, **kwargs) -> Any:
        response = self.request(method, path, **kwargs)
        try:
            return response.json()
        except ValueError:
            raise ServerError(f"{method} {path} answered {response.headers.get('content-type')}, not JSON") from None

    def close(self) -> None:
        self._http.close()


def based_on(transport: Transport, plan_id: int, revision, version=None, *, needed: bool = True) -> dict:
    """What a write is based on, as :meth:`Transport.request` keywords: an object ``version`` (checked
    against that object only), or a plan ``revision``, the caller's or with ``"latest"`` the plan's current
    one (fetched now). ``needed``: one of the two must be given."""
    if version is not None:
        if isinstance(version, bool) or not isinstance(version, numbers.Integral):
            raise InputError(f"must be the version the change is based on (an int), got {version!r}",
                             field="version")
        return {"version": int(version)}
    if revision is None:
        if needed:
            raise InputError("give the plan revision (or the version) this change is based on", field="revision")
        return {}
    return {"revision": plan_revision(transport, plan_id, revision)}


def plan_revision(transport: Transport, plan_id: int, revision) -> int:
    """The revision a write names: the caller's, or with ``"latest"`` the plan's current one (fetched now)."""
    if revision == "latest":
        return int(transport.json("GET", f"/api/plans/{int(plan_id)}")["revision"])
    if isinstance(revision, bool) or not isinstance(revision, numbers.Integral):
        raise InputError(f"must be the plan revision the change is based on (an int) or 'latest', got {revision!r}",
                         field="revision")
    return int(revision)
