"""Admission of HTTP requests: never more in flight in a process than the database pool can serve.

FastAPI runs every sync dependency and the endpoint as separate thread-pool calls, and a request's
session keeps its database connection from its first query until the dependency closes it. When more
requests hold connections than the pool has, the threads of newer requests block waiting for a
connection while the requests holding them wait for a thread to continue: nothing moves until the pool
times out (30 s, then 500s). The load benchmark hit exactly that at 25 users a process. Admitting fewer
requests than the pool has connections leaves one for every admitted request (WebSocket handlers take
theirs only inside a single thread call, from the connections left over); the rest wait their turn in
the event loop, which costs nothing.
"""
from __future__ import annotations

import asyncio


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
        async with self._slots:
            await self.app(scope, receive, send)
