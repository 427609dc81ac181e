"""Uploaded terrain files: validated as a DEM (and ortho) first, then kept content-addressed."""
from __future__ import annotations

import fcntl
import hashlib
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

from ..errors import InputError, TerrainError
from ..storage import plans as store
from ..terrain import Terrain
from ..terrain.published import keep_files
from .presentation import describe
from .versions import record_version

ALLOWED = {".tif", ".tiff", ".img", ".cub", ".jp2", ".png", ".jpg", ".jpeg"}
CHUNK = 1 << 20


def _suffix(filename: str, field: str) -> str:
    suffix = Path(filename or "").suffix.lower()
    if suffix not in ALLOWED:
        raise InputError(f"unsupported file type {suffix or '(none)'!r}; send one of {', '.join(sorted(ALLOWED))}",
                         field=field)
    return suffix


def _spool(stream, target: Path) -> str:
    """Copy a file-like object to ``target``, hashing as it goes; returns the sha256."""
    digest = hashlib.sha256()
    with open(target, "wb") as out:
        while chunk := stream.read(CHUNK):
            digest.update(chunk)
            out.write(chunk)
    return digest.hexdigest()


@contextmanager
def _workspace(incoming: Path):
    """A private folder for one upload, locked while it is in use.

    A process killed mid-upload leaves its folder unlocked (the kernel drops the
    lock), which is how :func:`sweep_incoming` tells leftovers from live uploads.
    """
    while True:
        folder = Path(tempfile.mkdtemp(dir=incoming))
        fd = os.open(folder, os.O_RDONLY)
        fcntl.flock(fd, fcntl.LOCK_EX)
        if folder.exists():  # a sweep may have taken it between mkdtemp and the lock
            break
        os.close(fd)
    try:
        yield folder
    finally:
        shutil.rmtree(folder, ignore_errors=True)
        os.close(fd)


def sweep_incoming(data_dir: Path) -> int:
    """Remove what uploads interrupted by a crash left in ``data_dir/incoming``; returns how many.

    Safe while other server processes share the data directory: a folder whose
    lock is held belongs to a live upload and is kept.

    Examples
    --------
    >>> data = Path(tempfile.mkdtemp())
    >>> (data / "incoming" / "tmp1234").mkdir(parents=True)  # what a killed upload left
    >>> sweep_incoming(data), list((data / "incoming").iterdir())
    (1, [])
    """
    incoming = Path(data_dir) / "incoming"
    removed = 0
    for entry in incoming.iterdir() if incoming.is_dir() else ():
        if not entry.is_dir():  # spool files of older versions, never locked
            entry.unlink(missing_ok=True)
            removed += 1
            continue
        try:
            fd = os.open(entry, os.O_RDONLY)
        except FileNotFoundError:  # a live upload just finished
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            continue
        shutil.rmtree(entry, ignore_errors=True)  # under the lock, so no upload can adopt it meanwhile
        os.close(fd)
        removed += 1
    return removed


def accept_upload(data_dir: Path, dem, dem_name: str, ortho=None, ortho_name: str | None = None):
    """Validate an uploaded DEM (± ortho) by opening it; keep it only if it opens.

    Returns ``(terrain, dem_file, ortho_file)`` with the content-addressed file
    names under ``data_dir/terrains``. A file that does not open is deleted,
    and its :class:`wits.TerrainError` says why; nothing is half-kept. The
    uploaded names choose only the file type, never where anything is written.
    """
    files = Path(data_dir) / "terrains"
    incoming = Path(data_dir) / "incoming"
    files.mkdir(parents=True, exist_ok=True)
    incoming.mkdir(parents=True, exist_ok=True)
    dem_suffix = _suffix(dem_name, "dem")
    ortho_suffix = _suffix(ortho_name, "ortho") if ortho is not None else None
    with _workspace(incoming) as work:
        dem_path, ortho_path = work / f"dem-upload{dem_suffix}", None
        dem_hash = _spool(dem, dem_path)
        ortho_hash = None
        if ortho is not None:
            ortho_path = work / f"ortho-upload{ortho_suffix}"
            ortho_hash = _spool(ortho, ortho_path)
        # Validation streams a big DEM into a cache of its own, dropped with the workspace: the kept
        # file gets its cache at first use, and a refused one leaves none behind.
        scratch = work / "cache"
        try:
            terrain = Terrain.open(dem_path, ortho=ortho_path, cache_dir=scratch)
        except TerrainError as exc:  # name the upload, never a path on the server
            message = exc.message
            for path, name in ((dem_path, dem_name or "dem"), (ortho_path, ortho_name or "ortho")):
                if path is not None:
                    message = message.replace(str(path), name).replace(path.name, name)
            message = message.replace(str(data_dir), "the data directory")
            raise TerrainError(message, field="dem" if exc.field in ("path", "band") else exc.field) from None
        kept = []
        for path, digest in ((dem_path, dem_hash), (ortho_path, ortho_hash)):
            if path is None:
                kept.append(None)
                continue
            name = digest + path.suffix
            if not (files / name).exists():
                os.replace(path, files / name)  # same file system: whole or absent, never half-written
            kept.append(name)
        keep_files(data_dir, *kept)  # with WITS_TILE_STORE, into the store too: other replicas open it there
        return terrain, kept[0], kept[1]


def record_upload(db, data_dir: Path, name: str, dem, dem_name: str, ortho=None, ortho_name: str | None = None,
                  user=None):
    """Accept an uploaded DEM (± ortho) with :func:`accept_upload` and record it as a terrain to prepare.

    The record is ``status="preparing"``: its tile files are made by its preparation job
    once the caller has committed it. Examples: ``record_upload(db, data_dir, "Gale", f, "dem.tif")``.
    """
    terrain, dem_file, ortho_file = accept_upload(data_dir, dem, dem_name, ortho, ortho_name)
    return store.add_terrain(db, name=name, kind="upload", dem_file=dem_file, ortho_file=ortho_file,
                             params={"dem": dem_name, "ortho": ortho_name if ortho is not None else None},
                             info=describe(terrain), created_by=user.id if user else None, status="preparing",
                             progress=0.0, version=record_version("upload", {}, dem_file, ortho_file))
