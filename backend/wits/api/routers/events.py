"""The event socket of a plan: the handshake's checks here; what an open socket does is api/plan_stream.py."""
from typing import Annotated

from fastapi import APIRouter, Query, WebSocket
from starlette.concurrency import run_in_threadpool

from ...storage import plans as store
from ..deps import Live
from ..live import event_json
from ..plan_stream import PlanStream
from ..socket_access import SUBPROTOCOL, Refused, authorise, credentials_of

router = APIRouter(tags=["events"])


def read_events(sessions, plan_id: int, after: int) -> list[dict]:
    """The plan's events after event ``after`` as the socket sends them (the read of api/live.PlanFeeds)."""
    with sessions() as db:
        return [event_json(e) for e in store.events_after(db, plan_id, after)]


@router.websocket("/api/plans/{plan_id}/events")
async def plan_events(websocket: WebSocket, plan_id: int, live: Live,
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
    ``{"type": "presence", "pointer", "selected", "dragging"}`` of its own. After a change, once the
    server has made the plan's new simulation ahead of the reads, ``{"type": "simulation_ready",
    "revision"}``. Events have no ``type``.
    """
    protocol = SUBPROTOCOL if SUBPROTOCOL in (websocket.scope.get("subprotocols") or []) else None
    changes = live.accounts.changes  # before the check: an account changed after it is checked again
    try:
        credentials = credentials_of(websocket)
        access, newest = await run_in_threadpool(authorise, live.sessions, credentials, plan_id)
    except Refused as refusal:
        # Accepted first so that the close code and reason reach the client (a close before the
        # handshake is an HTTP 403 that says nothing).
        await websocket.accept(subprotocol=protocol)
        await websocket.close(code=refusal.code, reason=refusal.reason)
        return
    await websocket.accept(subprotocol=protocol)
    stream = PlanStream(websocket, live, plan_id, credentials, access)
    await stream.run(newest if after is None else after, presence, changes)
