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


class PlanFeeds:
    """Reads of a plan's event log shared by the streams of this process, and at most ``slots`` at once.

    After a write, every stream of the plan wakes and asks for the events after the same id: one
    database read answers them all. And however many streams wake together, their reads take at
    most ``slots`` connections, the ones the request gate leaves for them (api/gate.py), so a burst
    of wake-ups never makes admitted requests wait for a connection.

    ``read(plan_id, after)`` is the (blocking) read, run in the thread pool.

    Examples
    --------
    >>> calls = []
    >>> feeds = PlanFeeds(lambda plan_id, after: calls.append((plan_id, after)) or [{"event_id": after + 1}])
    >>> async def three_streams():
    ...     return await asyncio.gather(*(feeds.after(7, 41) for _ in range(3)))
    >>> asyncio.run(three_streams()), calls
    ([[{'event_id': 42}], [{'event_id': 42}], [{'event_id': 42}]], [(7, 41)])
    """

    def __init__(self, read, slots: int = 4):
        self._read = read
        self._slots_n = slots
        self._slots: asyncio.Semaphore | None = None
        self._pending: dict[tuple[int, int], asyncio.Future] = {}

    async def after(self, plan_id: int, after: int) -> list[dict]:
        """The plan's events after event ``after``, in order."""
        key = (plan_id, after)
        pending = self._pending.get(key)
        if pending is None:
            pending = asyncio.ensure_future(self._one_read(plan_id, after))
            self._pending[key] = pending
            pending.add_done_callback(lambda _done: self._pending.pop(key, None))
        return await asyncio.shield(pending)  # one stream going away does not cancel the others' read

    async def _one_read(self, plan_id: int, after: int) -> list[dict]:
        return await self.run(self._read, plan_id, after)

    async def run(self, read, *args):
        """``read(*args)``, a blocking read of the streams (e.g. a socket checking its credential again,
        api/following.py), in the thread pool within the same ``slots``."""
        from starlette.concurrency import run_in_threadpool

        if self._slots is None:  # made on first use, inside the server's event loop
            self._slots = asyncio.Semaphore(self._slots_n)
        async with self._slots:
            return await run_in_threadpool(read, *args)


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
