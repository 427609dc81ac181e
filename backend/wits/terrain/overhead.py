"""Overhead images of a terrain: synthesized from the DEM, or an orthoimage registered to it.

Both return RGBA ``uint8`` arrays of shape (rows, cols, 4) in the raster frame of docs/design.md §3
(row 0 north, GDAL geotransform); transparent (alpha 0) means "no image here".
"""
from __future__ import annotations

import math
import os
import warnings

import numba as nb
import numpy as np
import rasterio
from affine import Affine
from rasterio.crs import CRS
from rasterio.enums import ColorInterp, Resampling
from rasterio.errors import CRSError, NotGeoreferencedWarning, RasterioError
from rasterio.warp import reproject, transform_bounds
from rasterio.windows import Window

from ..errors import InputError, TerrainError
from ..validation import finite_float, positive_float
from .reduced import read_reduced
from .untrusted import open_raster

# Mars colour ramp, low → high: basaltic sand, rust, ochre, bright dust. Roughly the tones of
# HiRISE colour / Mastcam mosaics of Gale crater (dark dunes low, dust-mantled highs).
_RAMP_T = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
_RAMP_RGB = np.array([[46, 31, 26], [94, 52, 36], [156, 82, 48], [196, 132, 78], [228, 196, 150]])
_AMBIENT = 0.25  # light on faces turned from the sun (sky, dust): shadows stay readable, not black
_MAX_SLOPE = 1e6  # |dz/dx| cap: beyond ~90 deg nothing changes, and p*p stays finite
_STATS_SAMPLES = 1 << 20  # percentile on ~1 M cells: exact enough, O(n) instead of a 16 M sort

try:  # GDAL errors raised during a read are CPLE_* exceptions outside rasterio.errors
    from rasterio._err import CPLE_BaseError
except ImportError:  # pragma: no cover - layout of a future rasterio
    CPLE_BaseError = RasterioError
_GDAL_ERRORS = (RasterioError, CPLE_BaseError, OSError)
# Stand-in CRS when neither the DEM nor the ortho has one: same on both sides, so no transform.
_LOCAL = CRS.from_wkt('LOCAL_CS["wits local",UNIT["metre",1]]')


def synthesize_overhead(z: np.ndarray, cell_size: float | tuple[float, float], *,
                        sun_azimuth_deg: float = 315.0,
                        sun_altitude_deg: float = 35.0) -> np.ndarray:
    """Overhead image of a DEM: hillshade times a Mars-tone height ramp.

    Parameters
    ----------
    z : array_like, shape (rows, cols)
        Heights in metres at cell centres, row 0 = north; NaN (or inf) = nodata.
    cell_size : float or (float, float)
        Cell width (x) and height (y) in metres.
    sun_azimuth_deg, sun_altitude_deg : float
        Sun direction: compass azimuth (clockwise from north) and elevation above the horizon.
        The default north-west sun is the cartographic convention, under which relief is not
        perceived inverted.

    Returns
    -------
    numpy.ndarray, shape (rows, cols, 4), uint8
        RGBA, one pixel per cell; nodata cells are (0, 0, 0, 0), valid ones have alpha 255.

    Examples
    --------
    >>> img = synthesize_overhead(np.array([[0.0, 1.0], [np.nan, 2.0]]), cell_size=1.0)
    >>> img.shape, img.dtype.name, img[..., 3].tolist()
    ((2, 2, 4), 'uint8', [[255, 255], [0, 255]])
    """
    z = np.asarray(z, dtype=np.float64)
    if z.ndim != 2 or 0 in z.shape:
        raise InputError(f"heights must be a non-empty 2-D array, got shape {z.shape}", field="z")
    pair = (cell_size, cell_size) if np.ndim(cell_size) == 0 else tuple(np.ravel(cell_size))
    if len(pair) != 2:
        raise InputError("must be a number or a pair (dx, dy)", field="cell_size")
    dx, dy = (positive_float(v, "cell_size") for v in pair)
    az = math.radians(finite_float(sun_azimuth_deg, "sun_azimuth_deg"))
    alt_deg = finite_float(sun_altitude_deg, "sun_altitude_deg")
    if not 0.0 < alt_deg <= 90.0:
        raise InputError(f"must be in (0, 90], got {alt_deg:g}", field="sun_altitude_deg")
    alt = math.radians(alt_deg)

    valid = np.isfinite(z)
    if not valid.any():
        return np.zeros(z.shape + (4,), dtype=np.uint8)
    lo, hi = _percentiles(z, valid)
    # Flat DEM: nothing to stretch, every cell gets the ramp's middle colour (scale 0, bin 128).
    scale, base = (255.0 / (hi - lo), 0.5) if hi > lo else (0.0, 128.5)
    sun = (math.sin(az) * math.cos(alt), math.cos(az) * math.cos(alt), math.sin(alt))
    out = np.empty(z.shape, dtype=np.uint32)
    _shade_kernel(np.ascontiguousarray(z), lo, scale, base, 1.0 / dx, 1.0 / dy, *sun,
                  _lut32(alt), out)
    return out.view(np.uint8).reshape(z.shape + (4,))


@nb.njit(cache=True, nogil=True, parallel=True, error_model="numpy")
def _shade_kernel(z, lo, scale, base, inv_dx, inv_dy, sx, sy, sz, lut, out):
    # One fused pass per cell (derivatives, Lambert shade, ramp bin, table look-up): the numpy
    # version of the same maths spends most of its time allocating 64 MB temporaries.
    rows, cols = z.shape
    for i in nb.prange(rows):
        for j in range(cols):
            zc = z[i, j]
            if not np.isfinite(zc):
                out[i, j] = 0  # transparent black
                continue
            zw = z[i, j - 1] if j > 0 else np.nan
            ze = z[i, j + 1] if j + 1 < cols else np.nan
            zn = z[i - 1, j] if i > 0 else np.nan
            zs = z[i + 1, j] if i + 1 < rows else np.nan
            p = _diff(zw, zc, ze) * inv_dx   # dz/dx, x = east
            q = _diff(zs, zc, zn) * inv_dy   # dz/dy, y = north (row 0 is north)
            p = min(max(p, -_MAX_SLOPE), _MAX_SLOPE)
            q = min(max(q, -_MAX_SLOPE), _MAX_SLOPE)
            # Lambert: cosine between the normal (-p, -q, 1)/|.| and the sun vector.
            shade = (sz - p * sx - q * sy) / math.sqrt(1.0 + p * p + q * q)
            s_bin = int(min(max(shade, 0.0), 1.0) * 255.0 + 0.5)
            h_bin = int(min(max((zc - lo) * scale, 0.0), 255.0) + base)
            out[i, j] = lut[(min(h_bin, 255) << 8) | s_bin]


@nb.njit(inline="always", cache=True, nogil=True, error_model="numpy")
def _diff(before, centre, after):
    # np.gradient made NaN-aware: central, one-sided next to nodata and at edges, 0 if isolated,
    # so cells bordering nodata keep their slope instead of turning black.
    if np.isfinite(before) and np.isfinite(after):
        return 0.5 * (after - before)
    if np.isfinite(after):
        return after - centre
    if np.isfinite(before):
        return centre - before
    return 0.0


def _percentiles(values: np.ndarray, valid: np.ndarray) -> tuple[float, float]:
    """2nd and 98th percentile of the valid values (a strided subsample if huge)."""
    step = max(1, int(math.sqrt(values.size / _STATS_SAMPLES)))
    sample = values[::step, ::step][valid[::step, ::step]]
    if sample.size < 1000:  # sparse valid area: the subsample may miss it, use everything
        sample = values[valid]
    return tuple(float(v) for v in np.percentile(sample, [2.0, 98.0]))


def _lut32(alt: float) -> np.ndarray:
    """Packed RGBA (native uint32) for every (height bin << 8 | shade bin)."""
    ramp = np.stack([np.interp(np.linspace(0, 1, 256), _RAMP_T, _RAMP_RGB[:, c])
                     for c in range(3)], axis=1)
    light = _AMBIENT + (1.0 - _AMBIENT) * np.linspace(0.0, 1.0, 256)
    # Normalised so flat ground shows the ramp colour itself; sunward faces brighten.
    light /= _AMBIENT + (1.0 - _AMBIENT) * math.sin(alt)
    lut = np.empty((256, 256, 4), dtype=np.uint8)
    lut[..., :3] = np.clip(ramp[:, None, :] * light[None, :, None] + 0.5, 0, 255)
    lut[..., 3] = 255
    return lut.reshape(-1, 4).view(np.uint32).ravel()


def register_ortho(path, *, bounds, crs_wkt: str | None, shape: tuple[int, int]) -> np.ndarray:
    """Read an orthoimage and resample it onto a DEM's grid.

    Parameters
    ----------
    path : str or os.PathLike
        GeoTIFF, JP2, or PNG/JPEG with a world file (``.pgw``/``.jgw``/``.wld``, read by GDAL).
    bounds : (x_min, y_min, x_max, y_max)
        Outer edges of the output grid, in the DEM's CRS.
    crs_wkt : str or None
        The DEM's CRS. An ortho without a CRS (world file) is assumed to be in it; an ortho in
        another CRS is reprojected. ``None``: the ortho's coordinates are taken as the DEM's.
    shape : (rows, cols)
        Output size; row 0 is the northern edge.

    Returns
    -------
    numpy.ndarray, shape (rows, cols, 4), uint8
        RGBA. Colour is bilinear, alpha nearest; where the ortho has no data (outside it, its
        alpha/mask/nodata) alpha is 0. Grey images become grey RGB; 16-bit and float images
        are stretched from their 2nd-98th percentile to 0-255.

    Raises
    ------
    TerrainError
        The file cannot be read, is not a raster, has no georeferencing or misses the bounds.

    Examples
    --------
    >>> from affine import Affine
    >>> from rasterio.io import MemoryFile
    >>> f = MemoryFile()  # a grey 4 m x 4 m ortho at x 0..4; the DEM spans x 2..6
    >>> with f.open(driver="GTiff", width=4, height=4, count=1, dtype="uint8",
    ...             crs="EPSG:32633", transform=Affine(1, 0, 0, 0, -1, 4)) as dst:
    ...     dst.write(np.full((1, 4, 4), 200, np.uint8))
    >>> img = register_ortho(f.name, bounds=(2, 0, 6, 4), crs_wkt="EPSG:32633", shape=(2, 4))
    >>> img[0].tolist()
    [[200, 200, 200, 255], [200, 200, 200, 255], [0, 0, 0, 0], [0, 0, 0, 0]]
    """
    try:
        x0, y0, x1, y1 = (finite_float(v, "bounds") for v in bounds)
        rows, cols = (int(v) for v in shape)
    except (TypeError, ValueError):
        raise InputError("bounds must be 4 numbers and shape 2 integers", field="bounds") from None
    if not (x1 > x0 and y1 > y0 and rows > 0 and cols > 0):
        raise InputError(f"empty grid: bounds {tuple(bounds)}, shape {tuple(shape)}",
                         field="bounds")
    try:
        dem_crs = CRS.from_user_input(crs_wkt) if crs_wkt else None
    except CRSError:
        raise InputError(f"not a CRS: {str(crs_wkt)[:80]!r}", field="crs_wkt") from None
    if dem_crs is not None and dem_crs.is_geographic:  # docs/design.md §3: the world frame is metric
        raise InputError("the DEM's CRS must be projected (metres), not degrees", field="crs_wkt")
    dst_transform = Affine((x1 - x0) / cols, 0.0, x0, 0.0, -(y1 - y0) / rows, y1)
    name = os.fspath(path)
    try:
        with warnings.catch_warnings():
            # rasterio warns of a missing geotransform and makes up an identity one: the file is refused
            # below with a clear message instead. Refused by that transform, not by recording the
            # warning: warnings are process-wide, and another thread's (a tile of another terrain being
            # encoded) would be taken for this file's.
            warnings.simplefilter("ignore", NotGeoreferencedWarning)
            try:  # allowed drivers, no references followed, size caps
                src = open_raster(name, "ortho", field="ortho")
            except TerrainError as exc:
                raise TerrainError(f"cannot read orthoimage {name!r}: {exc.message}", field="ortho") from None
            with src:
                if src.transform.is_identity:
                    how = "only ground control points" if src.gcps[0] else "no world file"
                    raise TerrainError(f"{name!r} has no georeferencing (no geotransform, {how})",
                                       field="ortho")
                return _register(src, name, (x0, y0, x1, y1), dem_crs, dst_transform, rows, cols)
    except _GDAL_ERRORS as exc:
        raise TerrainError(f"cannot read orthoimage {name!r}: {_detail(exc)}",
                           field="ortho") from None


def _register(src, name, bounds, dem_crs, dst_transform, rows, cols):
    T = src.transform
    src_crs, dst_crs = src.crs, dem_crs
    if src_crs is None:          # world file: it carries no CRS, so it is the DEM's
        src_crs = dst_crs = dem_crs or _LOCAL
    elif dst_crs is None:        # the DEM's CRS is unknown: take the ortho's coordinates as is
        if src_crs.is_geographic:
            raise TerrainError(f"{name!r} is in degrees, the DEM has no CRS", field="ortho")
        dst_crs = src_crs
    sb, why = bounds, "not finite"
    if src_crs != dst_crs:
        try:
            sb = transform_bounds(dst_crs, src_crs, *bounds, densify_pts=21)
        except _GDAL_ERRORS as exc:
            sb = (math.nan,) * 4
            why = _detail(exc).split(" from ")[0]  # PROJ goes on to dump both CRSs as JSON
        if not all(math.isfinite(v) for v in sb):
            names = [c.to_wkt().split('"')[1] for c in (dst_crs, src_crs)]  # WKT[ "name", ...
            raise TerrainError(f"cannot transform the DEM bounds from {names[0]} to {names[1]}, "
                               f"the CRS of {name!r}: {why}", field="ortho")
    # Source pixel window holding the bounds (corners through the inverse geotransform).
    inv = ~T
    cs = [inv.a * x + inv.b * y + inv.c for x in sb[::2] for y in sb[1::2]]
    rs = [inv.d * x + inv.e * y + inv.f for x in sb[::2] for y in sb[1::2]]
    c_lo, c_hi, r_lo, r_hi = min(cs), max(cs), min(rs), max(rs)
    if not (max(c_lo, 0) < min(c_hi, src.width) and max(r_lo, 0) < min(r_hi, src.height)):
        raise TerrainError(f"{name!r} (bounds {tuple(round(v, 3) for v in src.bounds)}) does not "
                           f"overlap the DEM bounds {bounds}", field="ortho")
    # Much finer than the output: read it decimated by an integer factor (GDAL uses overviews /
    # JP2 resolution levels), so a 0.25 m HiRISE image shown at 1 m costs 1/16 of the I/O and
    # bilinear does not alias; the integer factor keeps source pixels aligned with the grid.
    c0, w, fx = _window(c_lo, c_hi, src.width, max(1, int((c_hi - c_lo) / cols + 1e-6)))
    r0, h, fy = _window(r_lo, r_hi, src.height, max(1, int((r_hi - r_lo) / rows + 1e-6)))
    colour, alpha = _read(src, Window(c0, r0, w, h), (h // fy, w // fx), fx > 1 or fy > 1)
    src_transform = T @ Affine.translation(c0, r0) @ Affine.scale(fx, fy)
    lo, hi = _stretch(src)
    colour[:, alpha == 0] = np.nan  # excluded from the bilinear kernel, not blended in
    kw = dict(src_transform=src_transform, src_crs=src_crs, dst_transform=dst_transform,
              dst_crs=dst_crs, num_threads=min(4, os.cpu_count() or 1))
    out = np.zeros((rows, cols, 4), dtype=np.uint8)
    a = np.zeros((rows, cols), dtype=np.uint8)
    reproject(alpha, a, src_nodata=0, dst_nodata=0, resampling=Resampling.nearest, **kw)
    buf = np.empty((rows, cols), dtype=np.float32)  # one band at a time bounds the memory
    for k, band in enumerate(colour):
        reproject(band, buf, src_nodata=np.nan, dst_nodata=np.nan,
                  resampling=Resampling.bilinear, **kw)
        a[np.isnan(buf)] = 0
        v = np.where(np.isnan(buf), 0.0, (buf - lo) * (255.0 / (hi - lo)))
        out[..., k] = np.clip(v + 0.5, 0.0, 255.0).astype(np.uint8)
    if len(colour) == 1:  # grey: replicate to RGB
        out[..., 1] = out[..., 2] = out[..., 0]
    out[..., 3] = a
    out[a == 0] = 0  # transparent pixels carry no colour
    return out


def _read(src, window, out_shape, decimate):
    """(colour bands as float32 with NaN = invalid, alpha uint8) of ``window`` at ``out_shape``."""
    interp = list(src.colorinterp)
    a_band = next((i + 1 for i, c in enumerate(interp) if c == ColorInterp.alpha), None)
    if a_band is None and src.count in (2, 4):  # grey+alpha / RGBA, alpha not tagged as such
        a_band = src.count
    bands = [b for b in range(1, src.count + 1) if b != a_band]
    bands = bands[:3] if len(bands) >= 3 else bands[:1]
    palette = interp[bands[0] - 1] == ColorInterp.palette
    # Average when decimating (anti-aliasing); palette indices and masks only by nearest.
    rs = Resampling.average if decimate and not palette else Resampling.nearest
    data = read_reduced(src, bands, window, out_shape, rs)  # never the whole window at full resolution
    if a_band is None:  # the dataset mask: nodata value, internal/.msk mask, or all valid
        alpha = src.dataset_mask(window=window, out_shape=out_shape)
    else:  # an alpha band: kept as is if 8-bit (feathered edges), else opaque where > 0
        alpha = src.read(a_band, window=window, out_shape=out_shape)
        alpha = alpha if alpha.dtype == np.uint8 else np.where(alpha > 0, 255, 0).astype(np.uint8)
    if palette:  # expand the colour table first: interpolating indices makes no sense
        cmap = src.colormap(bands[0])
        rgba = np.array([cmap.get(i, (0, 0, 0, 0)) for i in range(256)], np.uint8)[np.minimum(data[0], 255)]
        data, alpha = np.moveaxis(rgba[..., :3], -1, 0), np.minimum(alpha, rgba[..., 3])
    colour = data.astype(np.float32)
    alpha[~np.isfinite(colour).all(axis=0)] = 0
    return colour, alpha


def _stretch(src) -> tuple[float, float]:
    """Values mapped to 0 and 255: identity for 8-bit, else the 2nd-98th percentile."""
    if all(d == "uint8" for d in src.dtypes) or src.colorinterp[0] == ColorInterp.palette:
        return 0.0, 255.0  # identity
    # Statistics of the whole image (not just the window) so that tiles of one ortho match;
    # a decimated read of at most ~1024² pixels is plenty for two percentiles.
    f = max(1, math.ceil(max(src.width, src.height) / 1024))
    full = Window(0, 0, src.width, src.height)
    colour, alpha = _read(src, full, (math.ceil(src.height / f), math.ceil(src.width / f)), False)
    vals = colour[:, alpha > 0]
    lo, hi = (float(v) for v in np.percentile(vals, [2.0, 98.0])) if vals.size else (0.0, 1.0)
    return (lo, hi) if hi > lo else (lo - 0.5, lo + 0.5)  # constant image: mid-grey


def _detail(exc: BaseException) -> str:
    """The most specific GDAL message in an exception chain ("Read failed" hides the cause)."""
    msgs = []
    while exc is not None and len(msgs) < 5:
        msgs.append(str(exc).strip())
        exc = exc.__cause__ or exc.__context__
    useful = [m for m in msgs if m and "previous exception" not in m]
    return (useful[-1] if useful else msgs[0])[:300]


def _window(lo: float, hi: float, size: int, f: int) -> tuple[int, int, int]:
    """(offset, length, factor) along one axis: clipped, padded for the bilinear kernel, and
    starting on a multiple of ``f`` from ``lo`` so decimated pixels stay aligned."""
    span = min(size, math.ceil(hi)) - max(0, math.floor(lo))
    f = max(1, min(f, span // 2))  # keep >= 2 decimated pixels, and the length below > 0
    off = math.floor(lo) - 2 * f
    if off < 0:
        off += math.ceil(-off / f) * f
    return off, (min(size, math.ceil(hi) + 2 * f) - off) // f * f, f
