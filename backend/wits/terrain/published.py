"""Where a process finds a version's prepared files: its data directory, or the tile store behind it.

Without ``WITS_TILE_STORE`` this is :func:`wits.terrain.prepare.prepare_terrain` into
``{data_dir}/tiles/{version}`` as always. With a store (docs/tiles.md "Tile store"):

- :func:`prepare_version` uses a version already published; otherwise it prepares into a private
  scratch folder, publishes that (``meta.json`` last) unless another replica finished first, and
  drops the scratch COGs;
- every process keeps ``{data_dir}/tiles/{version}/`` as a small local cache: a ``meta.json``
  whose COG entries are ``/vsis3/`` paths into the store, and the pyramid levels (memory-mapped).
  :func:`local_prepared` downloads it on first use, so a replica that never prepared the version
  serves it;
- uploaded and copied terrain files are kept in the store too (:func:`keep_files`) and opened from
  it (:func:`stored_file`) by processes that do not have them on disk.
"""
from __future__ import annotations

import json
import os
import shutil
import threading
from pathlib import Path

from ..errors import NotReadyError, WitsError
from .prepare import prepare_terrain, prepared_dir, read_meta
from .tilestore import TileStore

_STORES: dict[str, TileStore | None] = {}  # by resolved data directory
_LOCKS: dict[tuple, threading.Lock] = {}
_GUARD = threading.Lock()


def configure(data_dir, store: TileStore | None, *, check: bool = False) -> None:
    """Use ``store`` for the versions and terrain files of ``data_dir`` in this process (None: local only).

    With ``check`` the store is asked for its bucket first, so a wrong one is refused at start
    (:class:`wits.InputError` naming ``WITS_TILE_STORE``).

    Examples
    --------
    >>> configure("/tmp/wits-doc", None)
    >>> store_of("/tmp/wits-doc") is None
    True
    """
    if store is not None and check:
        store.check()
    _STORES[str(Path(data_dir).resolve())] = store


def store_of(data_dir) -> TileStore | None:
    """The tile store configured for ``data_dir``, or None."""
    return _STORES.get(str(Path(data_dir).resolve()))


def _lock(data_dir, version: str) -> threading.Lock:
    with _GUARD:
        return _LOCKS.setdefault((str(data_dir), version), threading.Lock())


def _part(parent: Path, name: str) -> Path:
    # Named like prepare's own .part folders (pid third), so sweep_partial removes a dead process's.
    return parent / f".{name}.{os.getpid()}.{threading.get_ident()}.part"


def _fetch(store: TileStore, data_dir, version: str, seed: Path | None = None, levels: bool = True) -> bool:
    """Make the local cache of a published version; False if the store has no whole version.

    ``seed``: a scratch folder just published from, whose pyramid levels are moved instead of
    downloaded again. ``levels=False``: ``meta.json`` only (the levels come when a terrain is loaded).
    """
    folder = prepared_dir(data_dir, version)
    tmp = _part(folder.parent, version)
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    try:
        if seed is not None and (seed / "pyramid").is_dir():
            os.replace(seed / "pyramid", tmp / "pyramid")
        if store.fetch(version, tmp, levels=levels) is None:
            return False
        try:
            os.rename(tmp, folder)
        except OSError:  # another thread or process of this data directory made it meanwhile
            if not (folder / "meta.json").exists():
                raise
        return True
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def prepare_version(terrain, data_dir, version: str, *, ortho=None, progress=None) -> dict:
    """The prepared files of ``version`` (made from ``terrain`` only if nobody has them); returns the meta.

    Parameters are those of :func:`wits.terrain.prepare.prepare_terrain`; ``terrain`` may be a
    callable returning the terrain, called only when the version must really be prepared.

    Examples
    --------
    >>> import tempfile, wits
    >>> t = wits.Terrain.synthetic(seed=1, size_m=20.0, cell_size=0.1)
    >>> prepare_version(t, tempfile.mkdtemp(), "0123456789abcdef")["version"]
    '0123456789abcdef'
    """
    folder = prepared_dir(data_dir, version)
    store = store_of(data_dir)
    if (folder / "meta.json").exists():
        return read_meta(folder)
    if store is None:
        return prepare_terrain(terrain() if callable(terrain) else terrain, folder, ortho=ortho, progress=progress)
    with _lock(data_dir, version):
        if (folder / "meta.json").exists() or _fetch(store, data_dir, version, levels=False):
            return read_meta(folder)  # published by another replica: not prepared again
        scratch = _part(folder.parent, "scratch")
        try:
            prepare_terrain(terrain() if callable(terrain) else terrain, scratch / version, ortho=ortho,
                            progress=progress)
            if not store.has(version):  # a replica that finished meanwhile published the same content
                store.publish(scratch / version, version)
            if not _fetch(store, data_dir, version, seed=scratch / version):
                raise NotReadyError(f"version {version} vanished from the tile store {store.url}", field="version")
        finally:
            shutil.rmtree(scratch, ignore_errors=True)  # the COGs live in the store now
    return read_meta(folder)


def local_prepared(data_dir, version: str, *, pyramid: bool = False) -> Path:
    """``prepared_dir(data_dir, version)``, first fetched from the tile store if it is not here yet.

    ``meta.json`` is enough for tiles (listing terrains downloads no pyramid); ``pyramid=True`` (a
    terrain being loaded) downloads the levels too. Raises :class:`wits.NotReadyError` (field
    ``version``) when the store cannot be read; a version the store does not have either is left to
    :func:`~wits.terrain.prepare.read_meta` to refuse.
    """
    folder = prepared_dir(data_dir, version)
    store = store_of(data_dir)
    if store is None or (folder / "meta.json").exists() and not pyramid:
        return folder
    with _lock(data_dir, version):
        try:
            if not (folder / "meta.json").exists():
                _fetch(store, data_dir, version, levels=pyramid)
            elif pyramid and read_meta(folder).get("store"):  # a cache made from the store: levels may be missing
                store.fetch_levels(version, folder, json.loads((folder / "meta.json").read_text()))
        except WitsError as exc:
            raise NotReadyError(f"the files of version {version} cannot be fetched: {exc.message}",
                                field="version") from None
    return folder


def stored_file(data_dir, name: str) -> str:
    """GDAL path of an uploaded or copied terrain file: on this disk if here, else in the tile store.

    Examples
    --------
    >>> stored_file("/data", "ab12.tif")
    '/data/terrains/ab12.tif'
    """
    local = Path(data_dir) / "terrains" / name
    store = store_of(data_dir)
    if store is None or local.exists():
        return str(local)
    return store.gdal_path("terrains", name)


def keep_files(data_dir, *names: str | None) -> None:
    """Upload the named files of ``{data_dir}/terrains`` to ``{store}/terrains/`` (no store: nothing).

    Names are content-addressed, so a file already in the store is not sent again.
    """
    store = store_of(data_dir)
    if store is None:
        return
    for name in names:
        if name and not store.exists("terrains", name):
            store.put_file(Path(data_dir) / "terrains" / name, "terrains", name)
