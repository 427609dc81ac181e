"""Preparing terrain records' tile files: a ``prepare_terrain`` job per record (docs/design.md §8.7).

A record is ``preparing`` until its files are written (:func:`wits.terrain.prepare.prepare_terrain`),
then ``ready``, or ``failed`` with the reason. Its job gives it progress, a cancel, the per-user limit
and the time cap; a job that ends without preparing it (cancelled, or its runner killed too often)
makes it ``failed`` as shown (:func:`~wits.terrains.presentation.shown_status`), and a new job can prepare it again
(:func:`reopen`). Several processes sharing the data directory take turns through an ``flock`` per
version, so a version is prepared once.
"""
from __future__ import annotations

import fcntl
import logging
import os
import time
from contextlib import contextmanager
from pathlib import Path
from types import SimpleNamespace

from ..errors import AlreadyExistsError, NotFoundError, NotReadyError, WitsError
from ..storage import jobs as jobs_store
from ..storage import plans as store
from ..terrain.published import prepare_version
from .loading import load, ortho_path
from .presentation import describe, shown_status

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


def prepare_record(sessions, data_dir, terrain_id: int, progress=None, pass_through: tuple = ()) -> str:
    """Prepare one record's files and store the outcome; returns its final status.

    An exception of a ``pass_through`` type (a job's stop, raised by ``progress``) ends the work with
    the record left as it was.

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
    except pass_through:
        raise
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


def reopen(db, terrain_id: int) -> None:
    """Make a record ``preparing`` again for a new job: refused while it is ready or being prepared."""
    record = store.get_terrain(db, terrain_id)
    job = jobs_store.preparations(db, [terrain_id]).get(terrain_id)
    status = shown_status(record, job)[0]
    if status == "ready":
        raise AlreadyExistsError(f"terrain {terrain_id} is ready: its files are prepared", field="terrain_id")
    if status == "preparing" and job is not None:
        raise NotReadyError(f"terrain {terrain_id} is being prepared (job {job.id})", field="terrain_id")
    record.status, record.progress, record.error = "preparing", 0.0, None
