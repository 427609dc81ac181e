import asyncio
from typing import Annotated

from fastapi import APIRouter, Query, WebSocket, WebSocketDisconnect
from starlette.concurrency import run_in_threadpool

from ...accounts import at_least
from ...errors import WitsError
from ...storage import accounts as users
from ...storage import plans as store
from ..deps import SESSION_COOKIE
from ..live import NOTIFIED_POLL_S, POLL_S, event_json, wait

router = APIRouter(tags=["events"])


def _authorise(app, websocket: WebSocket, plan_id: int, token: str | None) -> int:
    """Check the token and the plan; returns the newest event id (the stream starts after it)."""
    header = websocket.headers.get("authorization", "")
    secret = header.partition(" ")[2].strip() if header.lower().startswith("bearer ") else (token or "")
    cookie = websocket.cookies.get(SESSION_COOKIE)
    with app.state.sessions() as db:
        if secret:
            user = users.user_for_token(db, secret)
        elif cookie and _same_origin(websocket):
            session = users.session_for(db, cookie)
            user = session.user if session else None
        else:
            user = None
        if user is None or not at_least(user.role, "viewer"):
            raise PermissionError("authentication required")
        store.get_plan(db, plan_id)
        events = store.events_after(db, plan_id, 0)
        return events[-1].id if events else 0


def _same_origin(websocket: WebSocket) -> bool:
    """A cookie-authenticated socket must come from a page of this server (no cross-site hijacking)."""
    origin = websocket.headers.get("origin", "")
    return origin.split("://", 1)[-1] == websocket.headers.get("host", "")


def _fetch(app, plan_id: int, after: int) -> list[dict]:
    with app.state.sessions() as db:
        return [event_json(e) for e in store.events_after(db, plan_id, after)]


@router.websocket("/api/plans/{plan_id}/events")
async def plan_events(websocket: WebSocket, plan_id: int,
                      after: Annotated[int | None, Query(ge=0)] = None,
                      token: Annotated[str | None, Query(max_length=200)] = None):
    """Every change to the plan (hazards, waypoints, settings) with its revision and author, as it happens.

    Authenticate with ``Authorization: Bearer <token>`` (or ``?token=`` where a
    client cannot set headers). ``?after=<event_id>`` replays what was missed.
    """
    app = websocket.app
    try:
        newest = await run_in_threadpool(_authorise, app, websocket, plan_id, token)
    except (PermissionError, WitsError) as exc:
        await websocket.close(code=4401 if isinstance(exc, PermissionError) else 4404)
        return
    await websocket.accept()
    last = newest if after is None else after
    entry = app.state.wakeups.subscribe(plan_id)
    poll_s = NOTIFIED_POLL_S if app.state.engine.dialect.name == "postgresql" else POLL_S
    # Listen while we wait, so a client that goes away ends this handler at
    # once (and with it nothing holds up a server shutdown).
    receiver = asyncio.ensure_future(websocket.receive())
    try:
        while True:
            for message in await run_in_threadpool(_fetch, app, plan_id, last):
                await websocket.send_json(message)
                last = message["event_id"]
            await wait(entry[1], receiver, poll_s)
            if receiver.done():
                if receiver.result()["type"] == "websocket.disconnect":
                    break
                receiver = asyncio.ensure_future(websocket.receive())  # clients have nothing to say; ignore it
    except WebSocketDisconnect:
        pass
    finally:
        receiver.cancel()
        app.state.wakeups.unsubscribe(plan_id, entry)
