"""Uploaded terrain files: validated as a DEM (and ortho) first, then kept content-addressed."""
from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
from pathlib import Path

from ..errors import InputError, TerrainError
from ..terrain import Terrain

ALLOWED = {".tif", ".tiff", ".img", ".cub", ".jp2", ".png", ".jpg", ".jpeg"}
CHUNK = 1 << 20


def _suffix(filename: str, field: str) -> str:
    suffix = Path(filename or "").suffix.lower()
    if suffix not in ALLOWED:
        raise InputError(f"unsupported file type {suffix or '(none)'!r}; send one of {', '.join(sorted(ALLOWED))}",
                         field=field)
    return suffix


def _spool(stream, folder: Path, suffix: str) -> tuple[Path, str]:
    """Copy a file-like object to a temporary file in ``folder``, hashing as it goes."""
    digest = hashlib.sha256()
    fd, name = tempfile.mkstemp(suffix=suffix, dir=folder)
    with os.fdopen(fd, "wb") as out:
        while chunk := stream.read(CHUNK):
            digest.update(chunk)
            out.write(chunk)
    return Path(name), digest.hexdigest()


def accept_upload(data_dir: Path, dem, dem_name: str, ortho=None, ortho_name: str | None = None):
    """Validate an uploaded DEM (± ortho) by opening it; keep it only if it opens.

    Returns ``(terrain, dem_file, ortho_file)`` with the content-addressed file
    names under ``data_dir/terrains``. A file that does not open is deleted,
    and its :class:`wits.TerrainError` says why; nothing is half-kept.
    """
    files = Path(data_dir) / "terrains"
    incoming = Path(data_dir) / "incoming"
    files.mkdir(parents=True, exist_ok=True)
    incoming.mkdir(parents=True, exist_ok=True)
    spooled = []
    try:
        dem_path, dem_hash = _spool(dem, incoming, _suffix(dem_name, "dem"))
        spooled.append(dem_path)
        ortho_path = ortho_hash = None
        if ortho is not None:
            ortho_path, ortho_hash = _spool(ortho, incoming, _suffix(ortho_name, "ortho"))
            spooled.append(ortho_path)
        # Validation streams a big DEM into a cache of its own, dropped below: the kept file gets
        # its cache at first use, and a refused one leaves none behind.
        scratch = Path(tempfile.mkdtemp(dir=incoming, suffix=".cache"))
        spooled.append(scratch)
        try:
            terrain = Terrain.open(dem_path, ortho=ortho_path, cache_dir=scratch)
        except TerrainError as exc:  # name the upload, never a path on the server
            message = exc.message
            for path, name in ((dem_path, dem_name or "dem"), (ortho_path, ortho_name or "ortho")):
                if path is not None:
                    message = message.replace(str(path), name).replace(path.name, name)
            message = message.replace(str(scratch), "the cache").replace(str(data_dir), "the data directory")
            raise TerrainError(message, field="dem" if exc.field in ("path", "band") else exc.field) from None
        kept = []
        for path, digest in ((dem_path, dem_hash), (ortho_path, ortho_hash)):
            if path is None:
                kept.append(None)
                continue
            name = digest + path.suffix
            if not (files / name).exists():
                shutil.move(path, files / name)
            kept.append(name)
        return terrain, kept[0], kept[1]
    finally:
        for path in spooled:
            if path.is_dir():
                shutil.rmtree(path, ignore_errors=True)
            else:
                path.unlink(missing_ok=True)
