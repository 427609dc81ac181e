"""Reduced reads of big rasters (an ortho shown at 4096 px, checked at 8 px) in bounded memory.

GDAL answers a resampled read (``out_shape`` with average or bilinear) from the best overview, and
without one by reading the whole source window at full resolution first: a 10^6 x 10^6 ortho reduced to
8 x 8 px allocated 16 GB. :func:`read_reduced` keeps each GDAL read under :data:`CHUNK_PIXELS` source
pixels (after the overview GDAL will use), in output-aligned pieces; where one output pixel alone would
cover more, it samples (nearest, which GDAL reads block by block) instead of averaging.
"""
from __future__ import annotations

import math

import numpy as np

CHUNK_PIXELS = 1 << 22   # source pixels one GDAL read may cover: 4 M (about 50 MB for 3 bands as float32)


def read_reduced(src, indexes, window, out_shape, resampling):
    """``src.read(indexes, window=window, out_shape=(n,) + out_shape, resampling=resampling)`` in bounded memory.

    Parameters
    ----------
    src : rasterio dataset
    indexes : list of int
        Bands to read.
    window : rasterio.windows.Window
        Source window (whole pixels).
    out_shape : (rows, cols)
    resampling : rasterio.enums.Resampling

    Examples
    --------
    >>> from rasterio.io import MemoryFile
    >>> from rasterio.enums import Resampling
    >>> from rasterio.windows import Window
    >>> with MemoryFile() as f, f.open(driver="GTiff", width=4096, height=4096, count=1, dtype="uint8") as ds:
    ...     ds.write(np.arange(4096, dtype=np.uint8)[None, None, :].repeat(4096, 1))
    ...     a = read_reduced(ds, [1], Window(0, 0, 4096, 4096), (2, 2), Resampling.average)
    >>> a.shape
    (1, 2, 2)
    """
    from rasterio.enums import Resampling
    from rasterio.windows import Window

    rows, cols = out_shape
    n = len(indexes)
    fy, fx = window.height / rows, window.width / cols
    if resampling == Resampling.nearest or fx <= 1 and fy <= 1:
        return src.read(indexes, window=window, out_shape=(n, rows, cols), resampling=resampling)
    ov = max([f for f in src.overviews(indexes[0]) if f <= min(fx, fy)] + [1])
    per_pixel = max(1.0, fx / ov) * max(1.0, fy / ov)  # source pixels GDAL reads for one output pixel
    if per_pixel * rows * cols <= CHUNK_PIXELS:
        return src.read(indexes, window=window, out_shape=(n, rows, cols), resampling=resampling)
    if per_pixel > CHUNK_PIXELS:  # even one output pixel is too much to average: sample it
        return src.read(indexes, window=window, out_shape=(n, rows, cols), resampling=Resampling.nearest)
    step_c = max(1, min(cols, int(CHUNK_PIXELS // per_pixel)))
    step_r = max(1, int(CHUNK_PIXELS // (per_pixel * step_c)))
    out = np.empty((n, rows, cols), dtype=src.dtypes[indexes[0] - 1])
    for r0 in range(0, rows, step_r):
        r1 = min(rows, r0 + step_r)
        for c0 in range(0, cols, step_c):
            c1 = min(cols, c0 + step_c)
            y0, y1 = math.floor(window.row_off + r0 * fy), math.floor(window.row_off + r1 * fy)
            x0, x1 = math.floor(window.col_off + c0 * fx), math.floor(window.col_off + c1 * fx)
            out[:, r0:r1, c0:c1] = src.read(indexes, window=Window(x0, y0, x1 - x0, y1 - y0),
                                            out_shape=(n, r1 - r0, c1 - c0), resampling=resampling)
    return out
