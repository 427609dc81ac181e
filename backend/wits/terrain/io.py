"""Reading DEM files through rasterio/GDAL: GeoTIFF/COG, PDS3, PDS4, ISIS3.

Every failure becomes a :class:`wits.TerrainError` that says what is wrong
with the file; GDAL's own errors never reach the caller. Rasters larger than
:data:`BIG_CELLS` are streamed once, in row blocks, into a float32 cache file
and memory-mapped, so the process never holds the whole DEM.
"""
from __future__ import annotations

import hashlib
import math
import json
import os
import re
import shutil
import threading
from pathlib import Path, PurePosixPath
from typing import NamedTuple

import numpy as np

from ..errors import TerrainError
from .crs import METRE_NAMES, body_of, check_metric, local_metric_crs
from .untrusted import UnreadableFormat, max_pixels, open_raster

BIG_CELLS = 4096 * 4096          # above this a DEM is memory-mapped from a cache file
BLOCK_ROWS = 512
SENTINEL = 1e30                  # float32 special values (ISIS NULL/LRS/HRS, -3.4e38 fills)
HEIGHT_BAND = re.compile(r"height|elev|dem|dtm|altitude|^z$|topo", re.IGNORECASE)


class DemRaster(NamedTuple):
    """What :func:`open_dem` read: the heights and their georeferencing, from which ``Terrain.open`` builds
    the :class:`~wits.terrain.Terrain` (this module never imports the grid, so the grid may import it)."""

    z: np.ndarray
    origin: tuple[float, float]
    resolution: tuple[float, float]
    crs: str | None
    metadata: dict
    stats: dict


def open_dem(path, *, band: int | None = None, cache_dir=None, memory_map: bool | None = None) -> DemRaster:
    """Read a DEM file's heights and georeferencing (see ``Terrain.open``, which wraps it).

    ``path`` is a local path or a GDAL virtual path such as ``/vsis3/bucket/key`` (read under
    the caller's ``rasterio.Env(**wits.terrain.sources.gdal_env())``).
    """
    import rasterio
    from rasterio.errors import RasterioError

    virtual = is_virtual(path)
    p = PurePosixPath(path) if virtual else Path(path)
    if virtual:
        ident = _virtual_ident(str(path))
    else:
        if not p.exists():
            raise TerrainError(f"{p}: no such file", field="path")
        if p.is_dir():
            raise TerrainError(f"{p}: is a folder, not a DEM file", field="path")
        st = p.stat()
        ident = f"{p.resolve()}|{st.st_size}|{st.st_mtime_ns}"
    errors = []
    for candidate in ([str(path)] if virtual else _candidates(p)):
        try:  # the one door for outside rasters: allowed drivers, labels kept in their folder, size caps
            ds = open_raster(candidate, "dem", field="path", name=PurePosixPath(candidate).name)
        except UnreadableFormat as exc:  # maybe a raw image: its label beside it is tried next
            errors.append(exc)
            continue
        try:
            # A small GDAL block cache: a streamed DEM must not end up held in it.
            with rasterio.Env(CPL_DEBUG=False, GDAL_CACHEMAX=64 << 20), ds:
                return _read(ds, p, band, cache_dir, memory_map, ident)
        except (RasterioError, OSError, ValueError) as exc:
            errors.append(TerrainError(f"{p.name}: not a raster wits can read ({_gdal_message(exc)})", field="path"))
    raise TerrainError(errors[0].message, field="path")


def is_virtual(path) -> bool:
    """True for a GDAL virtual path (``/vsis3/...``, ``/vsimem/...``): opened by GDAL, not the OS.

    Examples
    --------
    >>> is_virtual("/vsis3/mars/dtm.tif"), is_virtual("/data/import/dtm.tif")
    (True, False)
    """
    return isinstance(path, str) and path.startswith("/vsi")


def _virtual_ident(path: str) -> str:
    """``path|size|mtime|etag`` of a virtual file, checked through GDAL (so a replaced object
    gets a new cache key); a missing one is refused before any open."""
    from . import vsi

    vsi.forget(path)  # GDAL's cached stat may be of an object replaced since
    st = vsi.stat(path)
    if st is not None and not st["exists"]:
        raise TerrainError(f"{PurePosixPath(path).name}: no such file (or no access to it)", field="path")
    st = st or {}
    return f"{path}|{st.get('size')}|{st.get('mtime')}|{st.get('etag')}"


def _candidates(p: Path) -> list[Path]:
    """The file itself, then the labels that may describe it (detached PDS3, PDS4)."""
    out = [p]
    if p.suffix.lower() in {".img", ".dat", ".raw"}:
        for suffix in (".LBL", ".lbl", ".xml", ".XML"):
            label = p.with_suffix(suffix)
            if label.exists():
                out.append(label)
    return out


def _gdal_message(exc: Exception) -> str:
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return re.sub(r"\s+", " ", text)[:200]


def _read(ds, p: Path, band: int | None, cache_dir, memory_map: bool | None, ident: str) -> DemRaster:
    from rasterio.enums import Resampling
    from rasterio.errors import RasterioError
    from rasterio.vrt import WarpedVRT
    from rasterio.warp import calculate_default_transform

    b = _height_band(ds, band, p.name)
    _check_size(ds.height, ds.width, p.name)  # before anything is read or warped: a header may lie
    unit = (ds.units[b - 1] or "").strip()
    if unit and unit.lower() not in METRE_NAMES:
        raise TerrainError(f"{p.name}: heights are in {unit!r}, not metres", field="path")
    t = ds.transform
    if ds.crs is None and t.is_identity:
        raise TerrainError(f"{p.name}: has no georeferencing (no CRS, no geotransform), so its cell size "
                           "is unknown; use Terrain.from_array(z, cell_size=...)", field="path")
    metadata = {"source": p.name, "driver": ds.driver, "band": b, "body": body_of(ds.crs),
                "nodata": None if ds.nodata is None else float(ds.nodata)}
    src = ds
    if ds.crs is not None and ds.crs.is_geographic:
        west, south, east, north = ds.bounds
        local = local_metric_crs(ds.crs, (west + east) / 2, (south + north) / 2)
        metadata["reprojected_from"] = ds.crs.to_wkt()
        # Keep each axis's own ground resolution: a degree of longitude shrinks
        # with cos(latitude), and square cells would blur the east-west detail.
        radius = float(ds.crs.to_dict().get("R") or ds.crs.to_dict().get("a") or 6_378_137.0)
        metres_per_degree = math.pi / 180.0 * radius
        res = (ds.res[0] * metres_per_degree * math.cos(math.radians((south + north) / 2)),
               ds.res[1] * metres_per_degree)
        transform, width, height = calculate_default_transform(ds.crs, local, ds.width, ds.height, *ds.bounds,
                                                               resolution=res)
        _check_size(height, width, p.name)
        src = WarpedVRT(ds, crs=local, transform=transform, width=width, height=height,
                        resampling=Resampling.bilinear, src_nodata=ds.nodata, nodata=np.nan, dtype="float32")
    elif ds.crs is not None:
        check_metric(ds.crs, p.name)
    t = src.transform
    if t.b != 0 or t.d != 0 or t.a <= 0 or t.e >= 0:
        raise TerrainError(f"{p.name}: the grid is rotated or not north-up ({tuple(t)[:6]}); "
                           "warp it to a north-up grid first", field="path")
    scale, offset = ds.scales[b - 1] or 1.0, ds.offsets[b - 1] or 0.0
    try:
        if memory_map or (memory_map is None and src.height * src.width > BIG_CELLS):
            z, stats = _cached(src, b, p, scale, offset, cache_dir, ident)
        else:
            z = _heights(src, b, None, scale, offset)
            stats = height_stats(z)
    except RasterioError as exc:
        raise TerrainError(f"{p.name}: the file is truncated or corrupt ({_gdal_message(exc)})", field="path") from None
    if stats["valid"] == 0:
        raise _no_valid_cell(p)
    crs_wkt = src.crs.to_wkt() if src.crs is not None else None
    if src is not ds:
        src.close()
    return DemRaster(z=z, origin=(t.c, t.f), resolution=(t.a, -t.e), crs=crs_wkt, metadata=metadata, stats=stats)


def _check_size(rows: int, cols: int, name: str) -> None:
    limit = max_pixels("dem")  # WITS_MAX_DEM_CELLS; the header was checked by open_raster, this is the warp's
    if rows * cols > limit:
        raise TerrainError(f"{name}: {rows:,} x {cols:,} cells is too large (over {limit:,} cells); "
                           "crop or resample it first", field="path")


def _no_valid_cell(p: Path) -> TerrainError:
    return TerrainError(f"{p.name}: the DEM has no valid cell (every cell is nodata or a special pixel)",
                        field="path")


def _height_band(ds, band: int | None, name: str) -> int:
    if band is not None:
        if not (isinstance(band, int) and 1 <= band <= ds.count):
            raise TerrainError(f"band must be between 1 and {ds.count}, got {band!r}", field="band")
        return band
    if ds.count == 1:
        return 1
    named = [i + 1 for i, d in enumerate(ds.descriptions) if d and HEIGHT_BAND.search(d)]
    if len(named) == 1:
        return named[0]
    kind = "an image (8-bit colour bands), not a DEM" if set(ds.dtypes) == {"uint8"} else "ambiguous"
    raise TerrainError(f"{name}: {ds.count} bands and none clearly holds heights ({kind}); "
                       "pass band=N to choose one", field="band")


def _heights(src, b: int, window, scale: float, offset: float) -> np.ndarray:
    """One window of heights as float32 with every kind of missing value as NaN."""
    from rasterio.enums import MaskFlags

    raw = src.read(b, window=window)
    z = raw.astype(np.float32) if raw.dtype != np.float32 else raw
    flags = src.mask_flag_enums[b - 1]
    if MaskFlags.all_valid in flags:
        missing = np.zeros(z.shape, dtype=bool)
    elif MaskFlags.nodata in flags and src.nodata is not None and not np.isnan(src.nodata):
        missing = raw == raw.dtype.type(src.nodata)  # no second pass through GDAL for the mask
    else:
        missing = src.read_masks(b, window=window) == 0
    if scale != 1.0 or offset != 0.0:
        z = (z * np.float32(scale) + np.float32(offset)).astype(np.float32)
    with np.errstate(invalid="ignore"):
        missing |= ~np.isfinite(z) | (np.abs(z) > SENTINEL)
    z[missing] = np.nan
    return z


def height_stats(z: np.ndarray) -> dict:
    """Valid-cell count and height range of an array (NaN = no height)."""
    valid = int(np.count_nonzero(~np.isnan(z)))
    if valid == 0:
        return {"valid": 0, "cells": int(z.size), "z_min": None, "z_max": None}
    return {"valid": valid, "cells": int(z.size), "z_min": float(np.nanmin(z)), "z_max": float(np.nanmax(z))}


def cache_root(cache_dir=None) -> Path:
    return Path(cache_dir or os.environ.get("WITS_CACHE_DIR") or Path.home() / ".cache" / "wits") / "dem"


def _cached(src, b: int, p: Path, scale: float, offset: float, cache_dir, ident: str):
    """Stream the band into a float32 cache file once; memory-map it ever after.

    ``ident`` (path or URI, size, mtime / ETag) keys the cache, so a replaced file gets a new one.
    """
    key = hashlib.sha1(f"{ident}|{b}|{src.crs}|{src.transform}".encode())
    root = cache_root(cache_dir)
    root.mkdir(parents=True, exist_ok=True)
    data, info = root / f"{key.hexdigest()[:24]}.f32", root / f"{key.hexdigest()[:24]}.json"
    rows, cols = src.height, src.width
    with _lock(data):  # threads of one process (a request, a preparation) stream it once
        if not (data.exists() and info.exists()):
            _fill(src, b, p, scale, offset, root, data, info)
    stats = json.loads(info.read_text())
    return np.memmap(data, dtype=np.float32, mode="r", shape=(rows, cols)), stats


_LOCKS: dict[Path, threading.Lock] = {}
_LOCKS_GUARD = threading.Lock()


def _lock(path: Path) -> threading.Lock:
    with _LOCKS_GUARD:
        return _LOCKS.setdefault(path, threading.Lock())


def _fill(src, b: int, p: Path, scale: float, offset: float, root: Path, data: Path, info: Path) -> None:
    needed = src.height * src.width * 4
    if shutil.disk_usage(root).free < needed * 1.05:
        raise TerrainError(f"{p.name}: its cache needs {needed / 1e9:.1f} GB, more than the cache folder "
                           "has free", field="path")
    # Unique per process and thread: other processes sharing the cache may stream it too.
    part = f".{os.getpid()}.{threading.get_ident()}"
    tmp, tmp_info = data.with_suffix(part + ".part"), info.with_suffix(part + ".json.part")
    try:
        stats = _stream(src, b, tmp, scale, offset)
        if stats["valid"] == 0:  # refused: keep no cache of a DEM that will never open
            raise _no_valid_cell(p)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    # Rename last: a crash mid-way leaves a .part file, never a cache that looks whole.
    os.replace(tmp, data)
    tmp_info.write_text(json.dumps(stats))
    os.replace(tmp_info, info)


def _stream(src, b: int, tmp: Path, scale: float, offset: float) -> dict:
    """Write the band to ``tmp`` as float32 in row blocks; returns its height stats."""
    from rasterio.windows import Window

    rows, cols = src.height, src.width
    stats = {"valid": 0, "cells": rows * cols, "z_min": None, "z_max": None}
    with open(tmp, "wb") as out:
        for r0 in range(0, rows, BLOCK_ROWS):
            block = _heights(src, b, Window(0, r0, cols, min(BLOCK_ROWS, rows - r0)), scale, offset)
            part = height_stats(block)
            if part["valid"]:
                stats["valid"] += part["valid"]
                stats["z_min"] = min(part["z_min"], stats["z_min"] if stats["z_min"] is not None else np.inf)
                stats["z_max"] = max(part["z_max"], stats["z_max"] if stats["z_max"] is not None else -np.inf)
            out.write(np.ascontiguousarray(block).tobytes())
    return stats
