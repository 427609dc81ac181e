"""Who an event socket is for: its credential (a bearer token, the subprotocol token, or this server's own
cookie; never a token in the URL), checked at the handshake and again while it is open.

A refusal is :class:`Refused`, carrying the close code: 4000 + the HTTP status it would have had.
"""
from __future__ import annotations

from fastapi import WebSocket

from ..accounts import at_least
from ..errors import WitsError
from ..storage import accounts as users
from ..storage import plans as store
from .deps import SESSION_COOKIE, effective_role


SUBPROTOCOL = "wits"  # offered with "bearer.<token>" by clients that cannot set headers
TOKEN_PROTOCOL = "bearer."
# Close codes: 4000 + the HTTP status the refusal would have had (RFC 6455 leaves 4000-4999 to applications).
UNAUTHENTICATED, FORBIDDEN, NOT_FOUND = 4401, 4403, 4404


class Refused(Exception):
    def __init__(self, code: int, reason: str):
        super().__init__(reason)
        self.code, self.reason = code, reason


def credentials_of(websocket: WebSocket) -> tuple[str, str | None]:
    """``("token", secret)``, ``("cookie", session id)`` or ``("none", None)``; a token in the URL is refused."""
    if "token" in websocket.query_params:
        raise Refused(UNAUTHENTICATED, "a token in the URL is refused (URLs end up in logs): send it as "
                                       "Authorization: Bearer, or in the Sec-WebSocket-Protocol")
    header = websocket.headers.get("authorization", "")
    if header.lower().startswith("bearer "):
        return "token", header.partition(" ")[2].strip()
    for protocol in websocket.scope.get("subprotocols") or []:
        if protocol.startswith(TOKEN_PROTOCOL):
            return "token", protocol[len(TOKEN_PROTOCOL):]
    cookie = websocket.cookies.get(SESSION_COOKIE)
    if cookie and _same_origin(websocket):
        return "cookie", cookie
    return "none", None


class Access:
    """Who a socket is for, as its credential says now: the user, their role on the plan, and until when
    the credential holds (None: for ever)."""

    def __init__(self, user, role: str, until):
        self.user_id, self.username, self.role, self.until = user.id, user.username, role, until


GONE = {"token": "the token was revoked or has expired, or its account was disabled",
        "cookie": "the session was closed or has expired, or its account was disabled"}


def _access(db, credentials: tuple[str, str | None], plan_id: int, unknown: str) -> Access:
    kind, secret = credentials
    found = users.credential(db, kind, secret) if secret else None
    if found is None:
        raise Refused(UNAUTHENTICATED, unknown)
    user, until = found
    if not at_least(user.role, "viewer"):
        raise Refused(FORBIDDEN, "the viewer role is needed")
    try:
        plan = store.get_plan(db, plan_id)
    except WitsError as exc:
        raise Refused(NOT_FOUND, str(exc)) from None
    return Access(user, effective_role(db, plan, user), until)


def authorise(sessions, credentials: tuple[str, str | None], plan_id: int) -> tuple[Access, int]:
    """The handshake's check of the caller and the plan: their :class:`Access`, and the newest event id
    (the stream starts after it); or :class:`Refused`."""
    with sessions() as db:
        access = _access(db, credentials, plan_id, "authentication required")
        return access, store.newest_event_id(db, plan_id)


def check_again(sessions, credentials: tuple[str, str], plan_id: int) -> Access:
    """An open socket's check (its account changed, or its period or credential ran out): its
    :class:`Access` now, or :class:`Refused`, and the socket is closed as the handshake would have been."""
    with sessions() as db:
        return _access(db, credentials, plan_id, GONE[credentials[0]])


def _same_origin(websocket: WebSocket) -> bool:
    """A cookie-authenticated socket must come from a page of this server (no cross-site hijacking)."""
    origin = websocket.headers.get("origin", "")
    return origin.split("://", 1)[-1] == websocket.headers.get("host", "")
