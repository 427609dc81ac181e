"""Preparing terrain records' tile files in the background: one worker thread per server process.

A record is ``preparing`` until its files are written (:func:`wits.terrain.prepare.prepare_terrain`),
then ``ready``, or ``failed`` with the reason. Several processes sharing the data directory take turns
through an ``flock`` per version, so a version is prepared once; a process that dies leaves its
records ``preparing`` and the next server start (:meth:`Preparer.resume`) finishes them.
"""
from __future__ import annotations

import fcntl
import logging
import os
import queue
import threading
import time
from contextlib import contextmanager
from pathlib import Path
from types import SimpleNamespace

from ..errors import NotFoundError, WitsError
from ..storage import plans as store
from ..terrain.prepare import sweep_partial
from ..terrain.published import prepare_version
from .terrains import describe, load, ortho_path

log = logging.getLogger("wits.preparation")


@contextmanager
def version_lock(data_dir, version: str):
    """Held while one process prepares ``version`` (others wait, then find it prepared)."""
    tiles = Path(data_dir) / "tiles"
    tiles.mkdir(parents=True, exist_ok=True)
    fd = os.open(tiles / f".{version}.lock", os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _set(sessions, terrain_id: int, **fields) -> None:
    with sessions.begin() as db:
        try:
            record = store.get_terrain(db, terrain_id)
        except NotFoundError:  # deleted meanwhile
            return
        for k, v in fields.items():
            setattr(record, k, v)


def clean_error(message: str, data_dir) -> str:
    """An error for users: no server folder in it."""
    return message.replace(str(Path(data_dir).resolve()), "the data directory").replace(str(data_dir),
                                                                                          "the data directory")


def prepare_record(sessions, data_dir, terrain_id: int, progress=None) -> str:
    """Prepare one record's files and store the outcome; returns its final status.

    Examples
    --------
    >>> prepare_record(app.state.sessions, settings.data_dir, 3)  # doctest: +SKIP
    'ready'
    """
    with sessions.begin() as db:
        r = store.get_terrain(db, terrain_id)
        if r.status != "preparing":
            return r.status
        record = SimpleNamespace(id=r.id, kind=r.kind, params=dict(r.params), dem_file=r.dem_file,
                                 ortho_file=r.ortho_file, version=r.version, status=r.status)
    last = [0.0]

    def report(fraction: float) -> None:
        if progress is not None:
            progress(fraction)
        now = time.monotonic()
        if now - last[0] >= 1.0 and fraction < 1:  # the database hears of it once a second
            last[0] = now
            _set(sessions, terrain_id, progress=round(fraction, 3))

    try:
        with version_lock(data_dir, record.version):
            terrain = load(record, data_dir)
            # With a tile store, a version another replica published is used, not prepared again.
            prepare_version(terrain, data_dir, record.version, ortho=ortho_path(record, data_dir), progress=report)
    except WitsError as exc:
        _set(sessions, terrain_id, status="failed", error=clean_error(str(exc), data_dir))
        return "failed"
    except Exception:  # noqa: BLE001 - a bug must not kill the worker; the record says it failed
        log.exception("preparing terrain %s failed", terrain_id)
        _set(sessions, terrain_id, status="failed", error="preparation failed (internal error; see the server log)")
        return "failed"
    info = {} if record.kind == "synthetic" else {"info": describe(terrain)}  # a big DEM's is complete only now
    _set(sessions, terrain_id, status="ready", progress=1.0, error=None, **info)
    return "ready"


class Preparer:
    """The background worker of one server process: prepares submitted records one after another."""

    def __init__(self, sessions, data_dir):
        self.sessions, self.data_dir = sessions, Path(data_dir)
        self._queue: queue.Queue[int] = queue.Queue()
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()

    def submit(self, terrain_id: int) -> None:
        with self._lock:  # the same lock as the worker's exit, so no id is left behind in the queue
            self._queue.put(terrain_id)
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name="wits-prepare", daemon=True)
                self._thread.start()

    def resume(self) -> int:
        """Queue every record left ``preparing`` (by a dead process, or by the migration); returns how many."""
        sweep_partial(self.data_dir)
        with self.sessions.begin() as db:
            ids = store.preparing_terrain_ids(db)
        for terrain_id in ids:
            self.submit(terrain_id)
        return len(ids)

    def idle(self) -> bool:
        return self._queue.unfinished_tasks == 0

    def _run(self) -> None:
        while True:
            try:
                terrain_id = self._queue.get(timeout=5)
            except queue.Empty:
                with self._lock:
                    if self._queue.empty():
                        self._thread = None
                        return
                continue
            try:
                prepare_record(self.sessions, self.data_dir, terrain_id)
            except Exception:  # noqa: BLE001 - e.g. the database is gone at shutdown
                log.exception("preparing terrain %s", terrain_id)
            finally:
                self._queue.task_done()
