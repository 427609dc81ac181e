"""Making a plan's new simulation before the web app asks for it (docs/service.md "Warm simulations").

Everyone who has a plan open in the web app asks for its new simulation as soon as they hear of a
change (the app refreshes it on each event), and the first of them would wait for the simulation and
its encoding. So after a commit, or a colleague process's NOTIFY, of a plan that a web-app socket here
follows, one background thread makes it: the :class:`~wits.plans.running.PlanRunner` caches it, and
the reads that follow are sent from the cache. Scripts' plain event streams do not count: they may
never read it, and making it for them would only spend CPU. Changes that come faster than it works
are coalesced: the thread reads the plan when it gets to it, so it makes the newest revision once.
Once made, ``on_ready(plan_id, revision)`` tells the plan's sockets here (``simulation_ready``).
"""
from __future__ import annotations

import logging
import os
import threading

from ..errors import WitsError
from ..storage import plans as store
from ..storage.db import read_snapshot
from ..plans.running import PlanRunner
from .compression import compressed

log = logging.getLogger("wits.warming")


def warming_enabled() -> bool:
    """``WITS_WARM_SIMULATIONS`` (default 1): 0 makes each simulation on its first read only."""
    return os.environ.get("WITS_WARM_SIMULATIONS", "1") != "0"


class Warmer:
    """``submit(plan_id)`` after a plan changed; ``stop()`` at shutdown."""

    def __init__(self, sessions, runner: PlanRunner, compress_from: int, on_ready=lambda plan_id, revision: None):
        self.sessions, self.runner, self.compress_from = sessions, runner, compress_from  # bytes
        self.on_ready = on_ready
        self._pending: dict[int, None] = {}  # insertion-ordered: the oldest change first
        self._cond = threading.Condition()
        self._stopping = False
        self._thread: threading.Thread | None = None

    def submit(self, plan_id: int) -> None:
        with self._cond:
            if self._stopping:
                return
            self._pending[plan_id] = None
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name="wits-warm", daemon=True)
                self._thread.start()
            self._cond.notify()

    def stop(self) -> None:
        with self._cond:
            self._stopping = True
            self._cond.notify()
        if self._thread is not None:
            self._thread.join(5)

    def _run(self) -> None:
        while True:
            with self._cond:
                while not self._pending and not self._stopping:
                    self._cond.wait()
                if self._stopping:
                    return
                plan_id = next(iter(self._pending))
                del self._pending[plan_id]
            try:
                self.warm(plan_id)
            except WitsError:
                pass  # deleted meanwhile, or its terrain is not ready: a read will say so
            except Exception:  # noqa: BLE001 - warming is a service; a read makes the state itself
                log.warning("warming plan %s failed", plan_id, exc_info=True)

    def warm(self, plan_id: int) -> None:
        """Make the plan's current simulation, in the form the web app asks for (Arrow, zstd)."""
        with self.sessions() as db:
            read_snapshot(db)  # the plan and its hazards of one revision, as a read request's
            plan = store.get_plan(db, plan_id)
            run = self.runner.simulation(db, plan)
        if len(run.form("arrow")) >= self.compress_from:  # smaller answers go out as they are
            compressed(run, "arrow", "zstd")
        self.on_ready(plan_id, plan.revision)
