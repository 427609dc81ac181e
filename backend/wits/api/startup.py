"""A server's start-up work, and whether it is done: what ``/api/health`` reports.

The solvers' kernels are loaded from numba's cache (or compiled, on a cold one) in a thread as soon as
the app is made, beside the migrations and the first-start work. Until that is done the server is
``starting``: ``/api/health`` answers 503 with ``Retry-After``, so a proxy, the compose healthcheck or a
test sends it no traffic yet, and the first request after ``ok`` never waits for the compiler (it
would otherwise wait 15-22 s on a fresh install; issue 24).
"""
from __future__ import annotations

import logging
import threading

from ..warmup import settle, warm_up

log = logging.getLogger("wits")


class Startup:
    """The start-up thread and its outcome.

    Examples
    --------
    >>> startup = Startup(work=lambda: None).begin()
    >>> startup.wait(5)
    True
    """

    def __init__(self, work=warm_up):
        self._work = work
        self._done = threading.Event()

    def begin(self) -> "Startup":
        threading.Thread(target=self._run, name="wits-warm-up", daemon=True).start()
        return self

    def _run(self) -> None:
        try:
            self._work()
        except Exception:  # a request that comes then compiles what it needs itself: serve anyway
            log.exception("wits: the solvers' warm-up failed")
        finally:
            settle()  # the start-up objects out of the collector's reach (warmup.settle)
            self._done.set()

    @property
    def ready(self) -> bool:
        return self._done.is_set()

    def wait(self, timeout: float | None = None) -> bool:
        return self._done.wait(timeout)
