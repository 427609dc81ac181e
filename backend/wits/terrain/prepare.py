"""The prepared files of a terrain (docs/tiles.md): COGs of the DEM, hillshade and ortho, the persisted
pyramid and ``meta.json``, in ``{data_dir}/tiles/{version}/``.

Everything is written into a private ``.{version}.{pid}.part`` folder beside the final one, each file
under a ``.part`` name renamed when whole, and the folder renamed into place last: a reader (the tile
server) sees a version's folder only once it is complete, a crash leaves only a ``.part`` folder
(:func:`sweep_partial` removes those of dead processes), and a failure removes what was written.
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import time
from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import InputError, NotFoundError, TerrainError
from .hillshade import write_hillshade
from .ortho import prepare_ortho

FORMAT = 1  # bump when the prepared files change meaning: every terrain then gets a new version
_VERSION = re.compile(r"^[0-9a-f]{16}$")
_DEM_ROWS = 1024  # rows per block when copying the DEM to its staging GeoTIFF (2 blocks of 512)
# GDAL's block cache while preparing. rasterio hands an integer to GDAL as bytes (a bare 512 would
# be 512 bytes, no cache at all); preparation runs inside the server, so it stays modest (64 MB:
# a 4096² DEM in 11 s, against 20 s with no cache and no faster with 128 MB).
CACHE_BYTES = 64 << 20


def content_version(parts: dict) -> str:
    """16 hex digits naming what a terrain's files are (docs/tiles.md ``version``).

    ``parts`` is JSON-able: a synthetic terrain's parameters, or (path, size, mtime) of each input.

    Examples
    --------
    >>> v = content_version({"kind": "synthetic", "seed": 1, "size_m": 100.0, "cell_size": 0.1})
    >>> len(v), v == content_version({"cell_size": 0.1, "size_m": 100.0, "seed": 1, "kind": "synthetic"})
    (16, True)
    """
    text = json.dumps({"format": FORMAT, **parts}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def prepared_dir(data_dir, version: str) -> Path:
    """The folder of a version's prepared files: ``data_dir/tiles/version``.

    Raises :class:`wits.InputError` (field ``version``) unless ``version`` is 16 lowercase hex digits,
    so a version taken from a URL can never name another folder.

    Examples
    --------
    >>> prepared_dir("/data", "0123456789abcdef").as_posix()
    '/data/tiles/0123456789abcdef'
    """
    if not isinstance(version, str) or not _VERSION.match(version):
        raise InputError(f"not a terrain version (16 hex digits): {str(version)[:40]!r}", field="version")
    return Path(data_dir) / "tiles" / version


def read_meta(folder) -> dict:
    """``meta.json`` of a prepared folder, with its file entries made absolute paths.

    ``dem``, ``hillshade`` and ``ortho`` (when prepared here) are stored relative to the folder and come
    back as absolute paths; a referenced ortho is its GDAL path as stored (a file or ``/vsis3/...``);
    ``pyramid`` lists the level files ``[level_1, level_2, ...]`` likewise. Raises
    :class:`wits.NotFoundError` (field ``version``) when the folder is not (yet) prepared.

    Examples
    --------
    >>> read_meta("/nowhere/tiles/0123456789abcdef")  # doctest: +SKIP
    Traceback (most recent call last):
    wits.errors.NotFoundError: ...
    """
    folder = Path(folder)
    try:
        meta = json.loads((folder / "meta.json").read_text())
    except FileNotFoundError:
        raise NotFoundError(f"terrain files of version {folder.name} are not prepared", field="version") from None
    for key in ("dem", "hillshade", "ortho"):
        if meta.get(key) and not meta.get(f"{key}_referenced"):
            meta[key] = str(folder / meta[key])
    meta["pyramid"] = [str(folder / p) for p in meta.get("pyramid", [])]
    return meta


def sweep_partial(data_dir) -> int:
    """Remove ``.part`` folders left in ``data_dir/tiles`` by dead processes; returns how many.

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp()); (d / "tiles" / ".0123456789abcdef.999999999.part").mkdir(parents=True)
    >>> sweep_partial(d)
    1
    """
    removed = 0
    tiles = Path(data_dir) / "tiles"
    for entry in tiles.glob(".*.part") if tiles.is_dir() else ():
        try:
            pid = int(entry.name.split(".")[2])
            os.kill(pid, 0)
            continue  # its process still runs: a live preparation
        except (ValueError, IndexError, ProcessLookupError):
            pass
        except PermissionError:
            continue
        shutil.rmtree(entry, ignore_errors=True)
        removed += 1
    return removed


class _Progress:
    """Reports the fraction done of weighted steps to a callback, at most every 0.2 s (and at 1)."""

    def __init__(self, callback, weights: dict[str, float]):
        self.callback, self.total = callback, sum(weights.values())
        self.weights, self.done, self.last = weights, 0.0, 0.0

    def step(self, name: str, fraction: float) -> None:
        if self.callback is None:
            return
        now = time.monotonic()
        value = (self.done + self.weights[name] * fraction) / self.total
        if now - self.last >= 0.2 or fraction >= 1:
            self.last = now
            self.callback(min(value, 1.0))
        if fraction >= 1:
            self.done += self.weights[name]


def _finish(tmp: Path, name: str) -> None:
    os.replace(tmp / f"{name}.part", tmp / name)


def _write_dem(terrain, tmp: Path, crs_wkt: str, report) -> None:
    """dem.tif: float32 COG, NaN nodata, DEFLATE + floating-point predictor, 512² blocks, AVERAGE overviews."""
    import rasterio
    import rasterio.shutil
    from affine import Affine
    from rasterio.windows import Window

    from .tiling import zoom_levels

    rows, cols = terrain.shape
    transform = Affine.translation(*terrain.origin) @ Affine.scale(terrain.resolution[0], -terrain.resolution[1])
    staging = tmp / "dem.stage.tif"
    with rasterio.open(staging, "w", driver="GTiff", width=cols, height=rows, count=1, dtype="float32",
                       nodata=np.nan, tiled=True, blockxsize=512, blockysize=512, transform=transform,
                       crs=crs_wkt, BIGTIFF="IF_SAFER") as dst:
        for r0 in range(0, rows, _DEM_ROWS):  # a memory-mapped DEM is read a block at a time
            n = min(_DEM_ROWS, rows - r0)
            dst.write(np.asarray(terrain.z[r0:r0 + n], dtype=np.float32), 1, window=Window(0, r0, cols, n))
            report(0.5 * (r0 + n) / rows)
        dst.set_band_unit(1, "metre")
    # Overviews down to the zoom-0 tile (docs/tiles.md): GDAL's AUTO stops at one 512² block.
    height_zoom = zoom_levels(terrain.bounds, terrain.cell_size)[2]
    count = {"OVERVIEW_COUNT": str(height_zoom)} if height_zoom > 0 else {}
    rasterio.shutil.copy(staging, tmp / "dem.tif.part", driver="COG", COMPRESS="DEFLATE", PREDICTOR="FLOATING_POINT",
                         BLOCKSIZE=512, OVERVIEWS="AUTO", OVERVIEW_RESAMPLING="AVERAGE", BIGTIFF="IF_SAFER",
                         NUM_THREADS="ALL_CPUS", **count)
    staging.unlink()
    _finish(tmp, "dem.tif")


def _write_pyramid(terrain, tmp: Path) -> list[str]:
    """pyramid/level_k.npy for k >= 1 (built by the terrain's own streaming :class:`Pyramid`)."""
    pyramid = terrain.pyramid()
    (tmp / "pyramid").mkdir()
    return [str(p.relative_to(tmp)) for p in pyramid.save(tmp / "pyramid")]


def prepare_terrain(terrain, out_dir, *, ortho=None, progress: Callable[[float], None] | None = None) -> dict:
    """Write the prepared files of docs/tiles.md for ``terrain`` into ``out_dir``; returns its meta.

    Parameters
    ----------
    terrain : wits.Terrain
        The DEM as opened (a big one memory-mapped; it is read in blocks, never whole).
    out_dir : path
        ``prepared_dir(data_dir, version)``; its name is the version. Already prepared: returned as is.
    ortho : str or path, optional
        GDAL path of the orthoimage (a file or ``/vsis3/...``), converted to a COG in the DEM's CRS
        unless it already is one with overviews (then referenced).
    progress : callable, optional
        Called with the fraction done (0..1), a few times a second at most.

    Raises
    ------
    TerrainError
        Naming the input (field ``dem`` or ``ortho``); nothing of ``out_dir`` is left behind.

    Examples
    --------
    >>> import tempfile, wits
    >>> t = wits.Terrain.synthetic(seed=1, size_m=20.0, cell_size=0.1)
    >>> out = prepared_dir(tempfile.mkdtemp(), content_version({"t": 1}))
    >>> sorted(prepare_terrain(t, out))[:3]
    ['bounds', 'cell_size', 'crs']
    """
    from rasterio.errors import RasterioError

    from .tiling import LOCAL_CRS_WKT, zoom_levels

    out_dir = Path(out_dir)
    version = out_dir.name
    if (out_dir / "meta.json").exists():
        return read_meta(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = out_dir.parent / f".{version}.{os.getpid()}.part"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    steps = _Progress(progress, {"dem": 3.0, "hillshade": 2.0, "pyramid": 1.0, "ortho": 4.0 if ortho else 0.0})
    crs_wkt = terrain.crs or LOCAL_CRS_WKT
    field = "dem"
    try:
        import rasterio

        with rasterio.Env(GDAL_NUM_THREADS="ALL_CPUS", GDAL_CACHEMAX=CACHE_BYTES, GDAL_TIFF_INTERNAL_MASK=True):
            _write_dem(terrain, tmp, crs_wkt, lambda f: steps.step("dem", f))
            steps.step("dem", 1.0)
            write_hillshade(terrain, tmp / "hillshade.tif.part", crs_wkt, lambda f: steps.step("hillshade", f))
            _finish(tmp, "hillshade.tif")
            steps.step("hillshade", 1.0)
            levels = _write_pyramid(terrain, tmp)
            steps.step("pyramid", 1.0)
            ortho_entry, ortho_res, referenced = None, None, False
            if ortho is not None:
                field = "ortho"
                ortho_entry, ortho_res, referenced = prepare_ortho(ortho, terrain, crs_wkt, tmp)
                steps.step("ortho", 1.0)
        minzoom, maxzoom, height_zoom = zoom_levels(terrain.bounds, terrain.cell_size, ortho_res)
        meta = {"format": FORMAT, "version": version, "dem": "dem.tif", "hillshade": "hillshade.tif",
                "ortho": ortho_entry, "ortho_referenced": referenced, "bounds": list(terrain.bounds),
                "crs": terrain.crs, "tms_crs": crs_wkt, "cell_size": terrain.cell_size,
                "resolution": list(terrain.resolution), "shape": list(terrain.shape), "ortho_res": ortho_res,
                "minzoom": minzoom, "maxzoom": maxzoom, "height_zoom": height_zoom, "pyramid": levels,
                "layers": ["ortho", "hillshade"] if ortho_entry else ["hillshade"]}
        (tmp / "meta.json.part").write_text(json.dumps(meta, indent=1))
        _finish(tmp, "meta.json")
        try:
            os.rename(tmp, out_dir)
        except OSError:  # another process prepared the same version meanwhile: same content, keep theirs
            if not (out_dir / "meta.json").exists():
                raise
            shutil.rmtree(tmp, ignore_errors=True)
    except TerrainError:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    except (RasterioError, OSError, ValueError, MemoryError) as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        what = "the orthoimage" if field == "ortho" else "the DEM"
        raise TerrainError(f"cannot prepare {what}: {str(exc).splitlines()[0][:200] if str(exc) else type(exc).__name__}",
                           field=field) from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if progress is not None:
        progress(1.0)
    return read_meta(out_dir)
