"""Request bodies bounded by what each route needs, and by time, before the app (or the gate) sees them.

- **Caps** (413 ``too_large``, declared or counted): the auth routes :data:`AUTH_BYTES`; the routes
  whose body is a file (multipart uploads: the upload limit, ``WITS_MAX_UPLOAD_MB``; the plan file of
  ``POST /api/plans/import``: the import files' 50 MiB); every other route ``WITS_MAX_JSON_KB``. The
  upload routes are found in the app's OpenAPI document (a ``multipart/form-data`` body), so a new
  one is never left on the JSON cap or a JSON route on the upload limit.
- **JSON bodies are read whole here**, within ``WITS_BODY_TIMEOUT_S`` of their headers (else 408
  ``too_slow``), and checked for nesting (:mod:`wits.jsontext`: 422 ``too_deep`` naming ``body``)
  before FastAPI parses them. Only then is the app called, so a slow body never holds a slot of the
  request gate (api/gate.py). Bodies over :data:`SMALL_BYTES` take turns, :data:`LARGE_AT_ONCE` at a
  time, so parsing them (a JSON text becomes ~25 times its size in Python objects) stays bounded.
- **File bodies stream** to the app (a terrain upload may be 2 GiB): each chunk within
  ``WITS_BODY_TIMEOUT_S`` of the last and on average :data:`MIN_STREAM_RATE` after the first
  ``WITS_BODY_TIMEOUT_S`` (else 408); the gate counts them only once they have arrived.
"""
from __future__ import annotations

import asyncio
import json
import re

from ..errors import InputError
from ..interchange.rows import MAX_FILE_BYTES
from ..jsontext import check_depth
from ..telemetry.text import MAX_BYTES as MAX_TELEMETRY_BYTES
from .errors import body as error_body

AUTH_BYTES = 16 * 1024      # a user name and a password, with room to spare
SMALL_BYTES = 64 * 1024     # larger JSON bodies take turns ...
LARGE_AT_ONCE = 2           # ... this many at once per process
MIN_STREAM_RATE = 16 * 1024  # bytes a second, on average, of a file body (after its first timeout_s)
STREAMED = "wits.streamed_body"  # scope key: the body reaches the app as it arrives (api/gate.py)
FILE_ROUTES = {("POST", "/api/plans/import"): MAX_FILE_BYTES,  # a plan file: read and checked by the route
               ("POST", "/api/plans/{plan_id}/drives"): MAX_TELEMETRY_BYTES + 64 * 1024}  # telemetry (+ form fields)


class BodyLimit:
    """ASGI middleware: per-route caps, deadlines and the nesting check (module docstring)."""

    def __init__(self, app, max_bytes: int, json_bytes: int = 8 * 2**20, timeout_s: float = 30.0, schema=None):
        self.app = app
        self.max_bytes, self.json_bytes, self.timeout_s = max_bytes, json_bytes, timeout_s
        self.schema = schema  # () -> the OpenAPI document, read on the first request
        self._files: list | None = None
        self._large: asyncio.Semaphore | None = None

    def _file_routes(self) -> list:
        if self._files is None:
            routes = [(m, p, cap) for (m, p), cap in FILE_ROUTES.items()]
            for path, operations in (self.schema()["paths"] if self.schema else {}).items():
                for method, op in operations.items():
                    if "multipart/form-data" in ((op.get("requestBody") or {}).get("content") or {}):
                        routes.append((method.upper(), path, self.max_bytes))
            self._files = [(m, re.compile(re.sub(r"\\\{[^/]*?\\\}", "[^/]+", re.escape(p)) + "$"), cap)
                           for m, p, cap in routes]
        return self._files

    def limit_for(self, method: str, path: str) -> tuple[int, bool]:
        """The cap of a request's body, and whether it streams (a file) rather than being read here."""
        if path.startswith("/api/auth/"):
            return AUTH_BYTES, False
        for m, pattern, cap in self._file_routes():
            if m == method and pattern.match(path):
                return cap, True
        return self.json_bytes, False

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        headers = dict(scope.get("headers") or [])
        declared = headers.get(b"content-length")
        if declared is None and b"transfer-encoding" not in headers or declared == b"0":
            return await self.app(scope, receive, send)  # no body: nothing to wait for
        limit, streamed = self.limit_for(scope["method"], scope["path"])
        if declared is not None and declared.isdigit() and int(declared) > limit:
            return await _refuse(send, 413, "too_large", f"the request body is over the limit of {limit:,} bytes")
        if streamed:
            scope[STREAMED] = True
            return await self._stream(scope, receive, send, limit)
        try:
            async with asyncio.timeout(self.timeout_s):
                body = await _read_all(receive, limit)
        except TimeoutError:
            return await _refuse(send, 408, "too_slow", f"the request body took over {self.timeout_s:g} s")
        except _TooLarge:
            return await _refuse(send, 413, "too_large", f"the request body is over the limit of {limit:,} bytes")
        if body is None:
            return  # the client left
        content_type = headers.get(b"content-type", b"application/json").split(b";")[0].strip().lower()
        if content_type == b"application/json" or content_type.endswith(b"+json"):
            try:
                check_depth(body, "body")
            except InputError as exc:
                return await _refuse(send, 422, exc.code, exc.message, close=False)
        replayed = False

        async def replay():
            nonlocal replayed
            if replayed:
                return await receive()  # http.disconnect, once the client goes
            replayed = True
            return {"type": "http.request", "body": body, "more_body": False}

        if len(body) <= SMALL_BYTES:
            return await self.app(scope, replay, send)
        if self._large is None:  # made on first use, inside the server's event loop
            self._large = asyncio.Semaphore(LARGE_AT_ONCE)
        async with self._large:
            await self.app(scope, replay, send)

    async def _stream(self, scope, receive, send, limit):
        seen = 0
        refusal = None
        started = False

        loop = asyncio.get_running_loop()
        t0 = loop.time()

        async def counting_receive():
            nonlocal seen, refusal
            # The next chunk within the timeout, and the body on average at MIN_STREAM_RATE after the first
            # timeout_s: a trickle of a byte a second would otherwise hold its connection for days.
            wait = min(self.timeout_s, t0 + self.timeout_s + seen / MIN_STREAM_RATE - loop.time())
            try:
                async with asyncio.timeout(max(wait, 0)):
                    message = await receive()
            except TimeoutError:
                refusal = (408, "too_slow", f"the request body stopped for {self.timeout_s:g} s or came slower "
                                            f"than {MIN_STREAM_RATE // 1024} KiB/s")
                raise _Refused from None
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > limit:
                    refusal = (413, "too_large", f"the request body is over the limit of {limit:,} bytes")
                    raise _Refused
            return message

        async def tracking_send(message):
            nonlocal started
            if refusal:
                # The app caught the error of its body reader and answers for itself (FastAPI: 400 "There
                # was an error parsing the body"): the answer is the refusal, the app's is dropped.
                if message["type"] == "http.response.start" and not started:
                    started = True
                    await _refuse(send, *refusal)
                return
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, counting_receive, tracking_send)
        except _Refused:
            if not started:
                await _refuse(send, *refusal)


async def _read_all(receive, limit: int) -> bytes | None:
    chunks, seen = [], 0
    while True:
        message = await receive()
        if message["type"] == "http.disconnect":
            return None
        chunk = message.get("body", b"")
        seen += len(chunk)
        if seen > limit:
            raise _TooLarge
        chunks.append(chunk)
        if not message.get("more_body"):
            return b"".join(chunks)


async def _refuse(send, status: int, code: str, message: str, close: bool = True):
    body = json.dumps(error_body(code, message, "body")).encode()
    headers = [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]
    if close:  # the rest of the body is not read: the connection cannot carry another request
        headers.append((b"connection", b"close"))
    await send({"type": "http.response.start", "status": status, "headers": headers})
    await send({"type": "http.response.body", "body": body})


class _TooLarge(Exception):
    pass


class _Refused(Exception):
    pass
