"""Slow clients on real sockets (loopback only, bounded in count and time): each sends the start of a
request at once and then one byte every ``every_s``, until the server closes the connection or the
time is up. Used by tests/test_slow_clients.py (the app alone) and tests/test_nginx_hostile.py."""
from __future__ import annotations

import socket
import threading
import time

import httpx

SLOW_HEAD = b"GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: "  # a header that never ends
SLOW_LOGIN = (b"POST /api/auth/login HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
              b"Content-Length: 4000\r\n\r\n{")  # then one byte of the body at a time
SLOW_UPLOAD = (b"POST /api/terrains HTTP/1.1\r\nHost: 127.0.0.1\r\n"
               b"Content-Type: multipart/form-data; boundary=b\r\nContent-Length: 100000\r\n\r\n--b\r\n")


class SlowClients:
    """``count`` connections to ``port`` trickling after ``start``; :attr:`closed_after` has, per
    connection, the seconds until the server closed it (None: still open when they stopped)."""

    def __init__(self, port: int, start: bytes, count: int = 30, every_s: float = 0.5, for_s: float = 30.0,
                 trickle: bool = True):
        self.trickle = trickle
        self.sockets = []
        for _ in range(count):
            s = socket.create_connection(("127.0.0.1", port), timeout=5)
            s.sendall(start)
            s.setblocking(False)
            self.sockets.append(s)
        self.answers: list[bytes] = [b""] * count
        self.closed_after: list[float | None] = [None] * count
        self.every_s, self.for_s = every_s, for_s
        self._stop = threading.Event()
        self.t0 = time.monotonic()
        self._thread = threading.Thread(target=self._trickle, daemon=True)
        self._thread.start()

    def _trickle(self) -> None:
        byte = b"a"  # of a header value, or of a body
        while not self._stop.is_set() and time.monotonic() - self.t0 < self.for_s:
            for i, s in enumerate(self.sockets):
                if self.closed_after[i] is not None:
                    continue
                try:
                    data = s.recv(65536)
                    if data:
                        self.answers[i] += data
                        continue
                    self.closed_after[i] = time.monotonic() - self.t0  # orderly close
                    continue
                except BlockingIOError:
                    pass
                except OSError:
                    self.closed_after[i] = time.monotonic() - self.t0
                    continue
                try:
                    if self.trickle:
                        s.send(byte)
                except BlockingIOError:
                    pass
                except OSError:
                    self.closed_after[i] = time.monotonic() - self.t0
            if all(c is not None for c in self.closed_after):
                return
            self._stop.wait(self.every_s)

    def all_closed_within(self, seconds: float) -> bool:
        """Wait (at most ``seconds`` from the start) until the server has closed every connection."""
        deadline = self.t0 + seconds
        while time.monotonic() < deadline and any(c is None for c in self.closed_after):
            time.sleep(0.2)
        return all(c is not None and c <= seconds for c in self.closed_after)

    def open_count(self) -> int:
        return sum(c is None for c in self.closed_after)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(10)
        for s in self.sockets:
            s.close()


def answers_within(url: str, seconds: float, headers: dict | None = None) -> int:
    """The status of ``GET url``, which must come within ``seconds`` (raises httpx.TimeoutException)."""
    with httpx.Client(timeout=seconds, headers=headers or {}) as c:
        return c.get(url).status_code
