"""Live plan events over WebSocket.

The plan_events table is the stream: a client gets every event after the
last one it saw, in order, from the database, so it works the same across
server processes. A write in this process wakes its subscribers at once;
writes in other processes are picked up by a short poll.
"""
from __future__ import annotations

import asyncio
import threading
from collections import defaultdict

from ..plans.payloads import PlanEvent

POLL_S = 0.25
# On PostgreSQL every process hears every commit by NOTIFY, so the poll is only a safety net (the
# listener reconnecting): at 0.25 s, 25 idle streams cost a process a tenth of a CPU in queries.
NOTIFIED_POLL_S = 2.0


class Wakeups:
    """Per-plan asyncio events that a worker thread can set after it commits."""

    def __init__(self):
        self._events: dict[int, set[tuple[asyncio.AbstractEventLoop, asyncio.Event]]] = defaultdict(set)
        self._lock = threading.Lock()

    def subscribe(self, plan_id: int) -> tuple[asyncio.AbstractEventLoop, asyncio.Event]:
        entry = (asyncio.get_running_loop(), asyncio.Event())
        with self._lock:
            self._events[plan_id].add(entry)
        return entry

    def unsubscribe(self, plan_id: int, entry) -> None:
        with self._lock:
            self._events[plan_id].discard(entry)

    def notify(self, plan_id: int) -> None:
        with self._lock:
            entries = list(self._events.get(plan_id, ()))
        for loop, event in entries:
            loop.call_soon_threadsafe(event.set)


def event_json(event) -> dict:
    """A stored event as the socket sends it: a :class:`~wits.plans.payloads.PlanEvent`."""
    return PlanEvent.of(event).model_dump(mode="json")


async def wait(event: asyncio.Event, receiver: asyncio.Task, poll_s: float = POLL_S) -> None:
    """Until a write wakes us, the client says something, or one poll interval passes."""
    waker = asyncio.ensure_future(event.wait())
    try:
        await asyncio.wait({waker, receiver}, timeout=poll_s, return_when=asyncio.FIRST_COMPLETED)
    finally:
        waker.cancel()
    event.clear()
