"""An open event socket of a plan (docs/design.md §8.5): the plan's events as they are written, the
presence of those who follow it with ``?presence=1``, and its credential checked again whenever its
account changes or its period runs out (api/following.py).
"""
from __future__ import annotations

import asyncio

from fastapi import WebSocket, WebSocketDisconnect

from .deps import LiveServices
from .following import RECHECK_S, SQLITE_RECHECK_S
from .live import NOTIFIED_POLL_S, POLL_S, wait
from .presence import parse
from .socket_access import Access, Refused, check_again


class PlanStream:
    """One accepted socket of ``plan_id`` for ``access``, sending from event ``last`` on (:meth:`run`)."""

    def __init__(self, websocket: WebSocket, live: LiveServices, plan_id: int, credentials, access: Access):
        self.websocket, self.live, self.plan_id = websocket, live, plan_id
        self.credentials, self.access = credentials, access
        # PostgreSQL's NOTIFY wakes the socket at once, so polling and rechecks can be rarer there.
        self.poll_s = NOTIFIED_POLL_S if live.notified else POLL_S
        self.recheck_s = RECHECK_S if live.notified else SQLITE_RECHECK_S

    async def run(self, last: int, presence: bool, changes: int) -> None:
        """Until the client goes or its credential no longer holds; ``changes`` is the accounts' change
        count read before the handshake checked the credential (a change since is checked again)."""
        live, plan_id = self.live, self.plan_id
        entry = live.wakeups.subscribe(plan_id)
        follower = live.accounts.follow_after(changes, self.access.user_id, entry[1], self.recheck_s)
        follower.checked(self.access.until)
        # Listen while we wait, so a client that goes away ends this handler at once (and with it
        # nothing holds up a server shutdown).
        receiver = asyncio.ensure_future(self.websocket.receive())
        member, outbox = (live.presence.join(plan_id, self.access.username, self.access.role, entry[1])
                          if presence else (None, ()))
        try:
            while True:
                last = await self._send(last, outbox)
                await wait(entry[1], receiver, self.poll_s)
                if follower.check_now() and not await self._check_again(follower, member):
                    break
                if receiver.done():
                    if not self._heard(receiver.result(), member):
                        break
                    receiver = asyncio.ensure_future(self.websocket.receive())
        except WebSocketDisconnect:
            pass
        finally:
            receiver.cancel()
            live.accounts.unfollow(self.access.user_id, follower)
            live.wakeups.unsubscribe(plan_id, entry)
            if member:
                live.presence.leave(plan_id, member)

    async def _send(self, last: int, outbox) -> int:
        """The plan's events after ``last``, then what presence has for this socket; the last event id sent."""
        for message in await self.live.feeds.after(self.plan_id, last):
            await self.websocket.send_json(message)
            last = message["event_id"]
        while outbox:
            await self.websocket.send_json(outbox.popleft())
        return last

    async def _check_again(self, follower, member) -> bool:
        """The credential checked again; False once the socket is closed for it."""
        try:
            now = await self.live.feeds.run(check_again, self.live.sessions, self.credentials, self.plan_id)
        except Refused as refusal:
            await self.websocket.close(code=refusal.code, reason=refusal.reason)
            return False
        follower.checked(now.until)
        if member and now.role != self.access.role:  # a role lowered (or raised): everyone sees it
            self.live.presence.update(self.plan_id, member, {"role": now.role})
        self.access = now
        return True

    def _heard(self, received: dict, member) -> bool:
        """What the client said: its presence, if it joined; False when it went away."""
        if received["type"] == "websocket.disconnect":
            return False
        state = parse(received.get("text") or "") if member else None
        if state is not None:  # anything else a client says is ignored
            self.live.presence.update(self.plan_id, member, state)
        return True
