"""The synthesized overhead image of a whole DEM as a COG, computed in row blocks.

The colouring is :func:`wits.terrain.overhead.synthesize_overhead`'s (hillshade × Mars height ramp),
cell for cell: the same kernel, the same 2nd/98th height percentiles from the same strided sample,
and each block read with one halo row above and below so that its edge cells see their true
neighbours. A memory-mapped 10⁸-cell DEM is never held whole: one block (≈ 4 M cells) at a time.
"""
from __future__ import annotations

import math

import numpy as np

from .overhead import _STATS_SAMPLES, _lut32, _shade_kernel

_BLOCK_CELLS = 1 << 22
SUN_AZIMUTH, SUN_ALTITUDE = 315.0, 35.0  # synthesize_overhead's defaults


def height_percentiles(z) -> tuple[float, float] | None:
    """2nd and 98th percentile of the valid heights, as ``synthesize_overhead`` computes them.

    None when no cell is valid. Only a strided sample (~1 M cells) is read; a DEM with fewer than
    1000 valid cells in it is scanned block-wise for all of them, as the original does.

    Examples
    --------
    >>> height_percentiles(np.arange(100.0).reshape(10, 10))
    (1.98, 97.02)
    """
    rows, cols = z.shape
    step = max(1, int(math.sqrt(rows * cols / _STATS_SAMPLES)))
    sub = np.asarray(z[::step, ::step], dtype=np.float64)
    sample = sub[np.isfinite(sub)]
    if sample.size < 1000:
        block = max(1, _BLOCK_CELLS // cols)
        parts = [b[np.isfinite(b)] for b in (np.asarray(z[r:r + block], np.float64) for r in range(0, rows, block))]
        sample = np.concatenate(parts)
    if sample.size == 0:
        return None
    return tuple(float(v) for v in np.percentile(sample, [2.0, 98.0]))


def write_hillshade(terrain, out, crs_wkt: str, report=None) -> None:
    """Write ``out`` as an RGBA COG (DEFLATE, 512² blocks, overviews) of the terrain's hillshade.

    Parameters
    ----------
    terrain : wits.Terrain
        Its ``z`` may be a memory map; it is read in row blocks.
    out : path
        The COG to write (a ``.part`` name: the caller renames it).
    crs_wkt : str
        The CRS written into the COG (the tile matrix set's).
    report : callable, optional
        Called with the fraction of rows done.

    Examples
    --------
    >>> import tempfile, pathlib, wits
    >>> t = wits.Terrain.synthetic(seed=1, size_m=20.0, cell_size=0.1)
    >>> write_hillshade(t, pathlib.Path(tempfile.mkdtemp()) / "h.tif", 'LOCAL_CS["m",UNIT["metre",1]]')
    """
    import rasterio
    import rasterio.shutil
    from affine import Affine
    from rasterio.enums import ColorInterp
    from rasterio.windows import Window

    from pathlib import Path

    out = Path(out)
    z = terrain.z
    rows, cols = z.shape
    dx, dy = terrain.resolution
    az, alt = math.radians(SUN_AZIMUTH), math.radians(SUN_ALTITUDE)
    sun = (math.sin(az) * math.cos(alt), math.cos(az) * math.cos(alt), math.sin(alt))
    lut = _lut32(alt)
    pct = height_percentiles(z)
    lo, hi = pct if pct else (0.0, 0.0)
    scale, base = (255.0 / (hi - lo), 0.5) if hi > lo else (0.0, 128.5)
    block = max(512, _BLOCK_CELLS // cols // 512 * 512)  # whole 512-row COG blocks per write
    transform = Affine.translation(*terrain.origin) @ Affine.scale(dx, -dy)
    staging = out.with_name(out.name + ".stage.tif")
    try:
        with rasterio.open(staging, "w", driver="GTiff", width=cols, height=rows, count=4, dtype="uint8",
                           tiled=True, blockxsize=512, blockysize=512, transform=transform, crs=crs_wkt,
                           photometric="RGB", BIGTIFF="IF_SAFER") as dst:
            dst.colorinterp = [ColorInterp.red, ColorInterp.green, ColorInterp.blue, ColorInterp.alpha]
            for r0 in range(0, rows, block):
                r1 = min(r0 + block, rows)
                h0, h1 = max(r0 - 1, 0), min(r1 + 1, rows)  # one halo row each side
                zz = np.ascontiguousarray(z[h0:h1], dtype=np.float64)
                rgba = np.empty(zz.shape, dtype=np.uint32)
                _shade_kernel(zz, lo, scale, base, 1.0 / dx, 1.0 / dy, *sun, lut, rgba)
                img = rgba.view(np.uint8).reshape(zz.shape + (4,))[r0 - h0:r0 - h0 + (r1 - r0)]
                dst.write(np.moveaxis(img, -1, 0), window=Window(0, r0, cols, r1 - r0))
                if report is not None:
                    report((r1) / rows)
        rasterio.shutil.copy(staging, out, driver="COG", COMPRESS="DEFLATE", PREDICTOR="YES", BLOCKSIZE=512,
                             OVERVIEWS="AUTO", OVERVIEW_RESAMPLING="AVERAGE", BIGTIFF="IF_SAFER",
                             NUM_THREADS="ALL_CPUS")
    finally:
        staging.unlink(missing_ok=True)
