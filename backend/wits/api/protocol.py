"""uvicorn's HTTP protocol (httptools) with a deadline for the request line and headers.

uvicorn bounds an idle keep-alive connection but not a request that is arriving: a client sending one
header byte every few seconds kept its connection for as long as it liked, and so did one that
connected and sent nothing. Here a request's line and headers must be complete within
``WITS_HEADER_TIMEOUT_S`` of its first byte (of the connection, for the first request) and within
:data:`MAX_HEAD_BYTES`; otherwise the connection is answered 408 (or 431) and closed. Bytes that keep
arriving after an answer (a body the app did not read) count as a new head, so they are bounded too.
The body's own deadline is the ASGI middleware's (api/limits.py). ``wits serve`` runs uvicorn with
``http=head_deadline(seconds)``.
"""
from __future__ import annotations

import json

from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol

from .errors import body as error_body

MAX_HEAD_BYTES = 64 * 1024  # request line and headers; nginx's default large_client_header_buffers take 32 KiB


def head_deadline(seconds: float) -> type:
    """The protocol class for uvicorn's ``http=``, with this header deadline."""
    return type("HeadDeadlineProtocol", (HeadDeadlineProtocol,), {"head_timeout_s": float(seconds)})


def _answer(status: int, reason: str, message: str) -> bytes:
    body = json.dumps(error_body("too_slow" if status == 408 else "too_large", message, "headers")).encode()
    return (f"HTTP/1.1 {status} {reason}\r\ncontent-type: application/json\r\nconnection: close\r\n"
            f"content-length: {len(body)}\r\n\r\n").encode() + body


class HeadDeadlineProtocol(HttpToolsProtocol):
    head_timeout_s = 10.0

    def connection_made(self, transport) -> None:
        super().connection_made(transport)
        self._head_timer = None
        self._head_bytes = 0
        self._arm()  # a connection that sends nothing is closed as well

    def _arm(self) -> None:
        self._head_bytes = 0
        self._head_timer = self.loop.call_later(self.head_timeout_s, self._expired)

    def _disarm(self) -> None:
        if self._head_timer is not None:
            self._head_timer.cancel()
            self._head_timer = None

    def _refuse(self, answer: bytes) -> None:
        self._disarm()
        if not self.transport.is_closing():
            self.transport.write(answer)
            self.transport.close()

    def _expired(self) -> None:
        self._head_timer = None
        if self._head_bytes == 0:
            self.transport.close()
        else:
            self._refuse(_answer(408, "Request Timeout", f"the request line and headers took over "
                                                         f"{self.head_timeout_s:g} s"))

    def data_received(self, data: bytes) -> None:
        if self._head_timer is None and (self.cycle is None or self.cycle.response_complete):
            self._arm()  # the first byte of the next request on a kept-alive connection
        if self._head_timer is not None:
            self._head_bytes += len(data)
        super().data_received(data)
        if self._head_timer is not None and self._head_bytes > MAX_HEAD_BYTES:
            self._refuse(_answer(431, "Request Header Fields Too Large",
                                 f"the request line and headers are over {MAX_HEAD_BYTES:,} bytes"))

    def on_headers_complete(self) -> None:
        self._disarm()
        super().on_headers_complete()

    def connection_lost(self, exc) -> None:
        self._disarm()
        super().connection_lost(exc)
