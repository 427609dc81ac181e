import asyncio
from typing import Annotated

from fastapi import APIRouter, Query, WebSocket, WebSocketDisconnect
from starlette.concurrency import run_in_threadpool

from ...accounts import at_least
from ...errors import WitsError
from ...storage import accounts as users
from ...storage import plans as store
from ..deps import SESSION_COOKIE, effective_role
from ..following import RECHECK_S, SQLITE_RECHECK_S
from ..live import NOTIFIED_POLL_S, POLL_S, event_json, wait
from ..presence import parse

router = APIRouter(tags=["events"])


SUBPROTOCOL = "wits"  # offered with "bearer.<token>" by clients that cannot set headers
TOKEN_PROTOCOL = "bearer."
# Close codes: 4000 + the HTTP status the refusal would have had (RFC 6455 leaves 4000-4999 to applications).
UNAUTHENTICATED, FORBIDDEN, NOT_FOUND = 4401, 4403, 4404


class Refused(Exception):
    def __init__(self, code: int, reason: str):
        super().__init__(reason)
        self.code, self.reason = code, reason


def _credentials(websocket: WebSocket) -> tuple[str, str | None]:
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


def _authorise(sessions, credentials: tuple[str, str | None], plan_id: int) -> tuple[Access, int]:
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


def read_events(sessions, plan_id: int, after: int) -> list[dict]:
    """The plan's events after event ``after`` as the socket sends them (the read of api/live.PlanFeeds)."""
    with sessions() as db:
        return [event_json(e) for e in store.events_after(db, plan_id, after)]


@router.websocket("/api/plans/{plan_id}/events")
async def plan_events(websocket: WebSocket, plan_id: int,
                      after: Annotated[int | None, Query(ge=0)] = None, presence: bool = False):
    """Every change to the plan (hazards, waypoints, settings) with its revision and author, as it happens.

    Authenticate with ``Authorization: Bearer <token>``, with the subprotocols ``wits`` and
    ``bearer.<token>`` where a client cannot set headers, or (a browser) with the session cookie from
    this server's own pages; never with a token in the URL. A refused socket is accepted and closed
    at once with code 4401 (no valid credentials), 4403 (role) or 4404 (no such plan) and the reason.
    ``?after=<event_id>`` replays what was missed. An open socket follows its account
    (api/following.py): a revoked token, a closed session or a disabled account closes it with 4401
    and the reason, and a changed role on the plan reaches its presence.

    ``?presence=1`` also joins the plan's presence (api/presence.py): the socket first gets
    ``{"type": "presence_all", "you", "members"}``, then ``{"type": "presence", "member"}`` and
    ``{"type": "presence_left", "id"}`` as people come, point, select, drag and go; it sends
    ``{"type": "presence", "pointer", "selected", "dragging"}`` of its own. Events have no ``type``.
    """
    app = websocket.app
    offered = websocket.scope.get("subprotocols") or []
    protocol = SUBPROTOCOL if SUBPROTOCOL in offered else None
    notified = app.state.engine.dialect.name == "postgresql"
    changes = app.state.accounts.changes
    try:
        credentials = _credentials(websocket)
        access, newest = await run_in_threadpool(_authorise, app.state.sessions, credentials, plan_id)
    except Refused as refusal:
        # Accepted first so that the close code and reason reach the client (a close before the
        # handshake is an HTTP 403 that says nothing).
        await websocket.accept(subprotocol=protocol)
        await websocket.close(code=refusal.code, reason=refusal.reason)
        return
    await websocket.accept(subprotocol=protocol)
    last = newest if after is None else after
    entry = app.state.wakeups.subscribe(plan_id)
    # The socket follows its account: checked again when it changes (api/following.py).
    follower = app.state.accounts.follow_after(changes, access.user_id, entry[1],
                                               RECHECK_S if notified else SQLITE_RECHECK_S)
    follower.checked(access.until)
    poll_s = NOTIFIED_POLL_S if notified else POLL_S
    # Listen while we wait, so a client that goes away ends this handler at
    # once (and with it nothing holds up a server shutdown).
    receiver = asyncio.ensure_future(websocket.receive())
    member, outbox = (app.state.presence.join(plan_id, access.username, access.role, entry[1]) if presence
                      else (None, ()))
    try:
        while True:
            for message in await app.state.feeds.after(plan_id, last):
                await websocket.send_json(message)
                last = message["event_id"]
            while outbox:
                await websocket.send_json(outbox.popleft())
            await wait(entry[1], receiver, poll_s)
            if follower.check_now():
                try:
                    now = await app.state.feeds.run(check_again, app.state.sessions, credentials, plan_id)
                except Refused as refusal:
                    await websocket.close(code=refusal.code, reason=refusal.reason)
                    break
                follower.checked(now.until)
                if member and now.role != access.role:  # a role lowered (or raised): everyone sees it
                    app.state.presence.update(plan_id, member, {"role": now.role})
                access = now
            if receiver.done():
                received = receiver.result()
                if received["type"] == "websocket.disconnect":
                    break
                state = parse(received.get("text") or "") if member else None
                if state is not None:  # anything else a client says is ignored
                    app.state.presence.update(plan_id, member, state)
                receiver = asyncio.ensure_future(websocket.receive())
    except WebSocketDisconnect:
        pass
    finally:
        receiver.cancel()
        app.state.accounts.unfollow(access.user_id, follower)
        app.state.wakeups.unsubscribe(plan_id, entry)
        if member:
            app.state.presence.leave(plan_id, member)
