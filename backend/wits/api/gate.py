"""Admission of HTTP requests: never more in flight in a process than the database pool can serve.

FastAPI runs every sync dependency and the endpoint as separate thread-pool calls, and a request's
session keeps its database connection from its first query until the dependency closes it. When more
requests hold connections than the pool has, the threads of newer requests block waiting for a
connection while the requests holding them wait for a thread to continue: nothing moves until the pool
times out (30 s, then 500s). The load benchmark hit exactly that at 25 users a process. Admitting fewer
requests than the pool has connections leaves one for every admitted request (WebSocket handlers take
theirs only inside a single thread call, from the connections left over); the rest wait their turn in
the event loop, which costs nothing.

A request is admitted once its body has arrived: api/limits.py reads JSON bodies before the gate, and
a file body that streams to the app (an upload) takes its slot when its last chunk is received, or
when the app answers first. So slow bodies, which anyone can send before being authenticated, never
hold the slots that everyone else's requests wait for (FastAPI reads a multipart body before it runs
the route's dependencies, so no database connection is taken before that).
"""
from __future__ import annotations

import asyncio

from .limits import STREAMED


class RequestGate:
    """ASGI middleware letting at most ``limit`` HTTP requests run at once (WebSockets pass).

    Example
    -------
    >>> async def app(scope, receive, send):
    ...     await send({"type": "done"})
    >>> sent = []
    >>> async def send(message):
    ...     sent.append(message["type"])
    >>> asyncio.run(RequestGate(app, limit=1)({"type": "http"}, None, send))
    >>> sent
    ['done']
    """

    def __init__(self, app, limit: int):
        if limit < 1:
            raise ValueError("limit must be at least 1")
        self.app = app
        self.limit = limit
        self._slots: asyncio.Semaphore | None = None

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        if self._slots is None:  # made on first use, inside the server's event loop
            self._slots = asyncio.Semaphore(self.limit)
        if scope.get(STREAMED):
            return await self._when_received(scope, receive, send)
        async with self._slots:
            await self.app(scope, receive, send)

    async def _when_received(self, scope, receive, send):
        held = False

        async def admit():
            nonlocal held
            if not held:
                await self._slots.acquire()
                held = True

        async def receiving():
            message = await receive()
            if message["type"] != "http.request" or not message.get("more_body"):
                await admit()
            return message

        async def sending(message):
            await admit()
            await send(message)

        try:
            await self.app(scope, receiving, sending)
        finally:
            if held:
                self._slots.release()
