"""Registering terrain files that already sit on the server or in S3 (``wits terrain add``, the register route).

The sources are checked against the terrain roots (:mod:`wits.terrain.sources`) and opened as a
DEM and ortho before anything is recorded, so bad input is refused with nothing left behind; the
files are then referenced in place (kind ``"file"``) or copied into the data directory.
"""
from __future__ import annotations

import os
import shutil
import warnings
from pathlib import Path

from ..errors import TerrainError
from ..storage import plans as store
from ..terrain import Terrain
from ..terrain.io import BIG_CELLS
from ..terrain.ortho import check_ortho
from ..terrain.prepare import content_version
from ..terrain.published import keep_files, prepare_version
from ..terrain.sources import resolve
from ..terrain.untrusted import UnreadableFormat, open_raster
from .presentation import describe
from .versions import record_version


def _header(source, field: str) -> tuple[int, int] | None:
    """Rows and columns from the file's header, refusing one too large; None if GDAL cannot open it.

    The file is opened by :func:`wits.terrain.untrusted.open_raster` (allowed drivers, a label's files kept
    in its folder, no network but the file itself, the size caps). A DEM in no allowed format may still be
    one through its label (detached PDS3): the caller then opens it as a DEM, which tries the labels.
    """
    from rasterio.errors import NotGeoreferencedWarning

    try:
        with warnings.catch_warnings():  # georeferencing is checked, and said, by the DEM and ortho checks
            warnings.simplefilter("ignore", NotGeoreferencedWarning)
            with open_raster(source.gdal_path, field, field=field, name=source.name) as ds:
                return ds.height, ds.width
    except UnreadableFormat as exc:
        if field == "dem":
            return None
        raise TerrainError(exc.message.replace(source.name, source.uri, 1), field=field) from None
    except TerrainError as exc:
        raise TerrainError(exc.message.replace(source.gdal_path, source.name), field=field) from None


def _open_checked(dem, ortho, cache_dir) -> Terrain:
    """The DEM opened (and the ortho checked against it), errors naming the inputs as given."""
    try:
        terrain = Terrain.open(dem.gdal_path, cache_dir=cache_dir)
    except TerrainError as exc:
        raise TerrainError(exc.message.replace(dem.gdal_path, dem.uri), field="dem") from None
    if ortho is not None:
        try:
            check_ortho(ortho.gdal_path, terrain)
        except TerrainError as exc:
            raise TerrainError(exc.message.replace(ortho.gdal_path, ortho.uri).replace(Path(ortho.gdal_path).name,
                                                                                       ortho.uri), field="ortho") from None
    return terrain


def _copy(source, files: Path) -> str:
    """Copy a source (with its sidecar files) into ``files``; returns the stored name."""
    import rasterio.shutil

    files.mkdir(parents=True, exist_ok=True)
    name = content_version({"copy": source.fingerprint}) + Path(source.name).suffix.lower()
    if not (files / name).exists():
        tmp = files / f".{name}.{os.getpid()}.part"
        try:
            if source.kind == "file" and not Path(source.gdal_path).with_suffix(".LBL").exists():
                shutil.copyfile(source.gdal_path, tmp)
            else:
                rasterio.shutil.copyfiles(source.gdal_path, str(tmp))
            os.replace(tmp, files / name)
        finally:
            tmp.unlink(missing_ok=True)
    return name


def inputs(dem: str, ortho: str | None, roots) -> tuple:
    """The resolved ``(dem, ortho)`` sources; refused (field ``dem``/``ortho``) outside the roots."""
    return resolve(dem, roots, "dem"), resolve(ortho, roots, "ortho") if ortho else None


def register_terrain(db, data_dir, roots, *, name: str, dem: str, ortho: str | None = None, copy: bool = False,
                     user=None, status: str = "preparing"):
    """Check and record a terrain registered from server files; returns its record (``status``).

    A DEM of at most 16 M cells is opened whole now (every check of an upload); a bigger one is checked
    by its header here and opened by the preparation, whose failure then marks the record failed.

    Examples
    --------
    >>> record = register_terrain(db, data_dir, roots, name="Gale", dem="/srv/dems/gale.tif")  # doctest: +SKIP
    >>> record.kind, record.status  # doctest: +SKIP
    ('file', 'preparing')
    """
    dem_src, ortho_src = inputs(dem, ortho, roots)
    shape = _header(dem_src, "dem")
    if ortho_src is not None:
        _header(ortho_src, "ortho")
    info = {"shape": list(shape or ())}
    if shape is None or shape[0] * shape[1] <= BIG_CELLS:
        info = describe(_open_checked(dem_src, ortho_src, Path(data_dir) / "cache"))
    dem_file = ortho_file = None
    if copy:
        files = Path(data_dir) / "terrains"
        dem_file = _copy(dem_src, files)
        ortho_file = _copy(ortho_src, files) if ortho_src else None
        keep_files(data_dir, dem_file, ortho_file)  # with WITS_TILE_STORE, where other replicas read it
    sources = {key: {"gdal_path": s.gdal_path, "fingerprint": s.fingerprint, "name": s.name}
               for key, s in (("dem", dem_src), ("ortho", ortho_src)) if s is not None}
    params = {"dem": dem, "ortho": ortho, "copy": bool(copy), "sources": {} if copy else sources}
    version = record_version("file", params, dem_file, ortho_file)
    return store.add_terrain(db, name=name, kind="file", params=params, dem_file=dem_file, ortho_file=ortho_file,
                             info=info, created_by=user.id if user else None, status=status, progress=0.0,
                             version=version)


def create_synthetic_terrain(db, data, user, data_dir=None) -> object:
    """Record a synthetic terrain; with ``data_dir`` its tile files are prepared now (small: ready at once),
    without, it stays ``preparing`` for the background worker."""
    terrain = Terrain.synthetic(seed=data.seed, size_m=data.size_m, cell_size=data.cell_size)
    params = {"seed": data.seed, "size_m": data.size_m, "cell_size": data.cell_size}
    version = record_version("synthetic", params, None, None)
    status = "preparing"
    if data_dir is not None:
        prepare_version(terrain, data_dir, version)
        status = "ready"
    return store.add_terrain(db, name=data.name, kind="synthetic", params=params, info=describe(terrain),
                             created_by=user.id if user else None, status=status,
                             progress=1.0 if status == "ready" else 0.0, version=version)
