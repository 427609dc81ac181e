"""Image and height tiles of a terrain's prepared COGs, read by rio-tiler (docs/tiles.md).

A tile is addressed in the terrain's own TileMatrixSet (:mod:`wits.terrain.tiling`);
the prepared COGs carry the same CRS, so rio-tiler reads plain windows (GDAL
picks the internal overview whose resolution is the zoom's) and never warps.

Opening a COG costs a few milliseconds (more on S3), far more than a warm tile,
so :class:`ReaderPool` keeps open readers per process. A GDAL dataset handle
must not be used by two threads at once: the pool lends each reader to one
thread at a time and opens another when all of a file's readers are busy.
"""
from __future__ import annotations

import contextlib
import threading
from collections import OrderedDict

import numpy as np

from ..errors import NotFoundError

#: Samples per side of a height tile: 256 pixel centres plus a one-pixel border.
HEIGHT_SAMPLES = 258

#: Image formats a tile may be asked in, with the GDAL driver and media type.
FORMATS = {"png": ("PNG", "image/png"), "jpg": ("JPEG", "image/jpeg"), "webp": ("WEBP", "image/webp")}


def check_tile(tms, z: int, x: int, y: int) -> None:
    """Refuse a tile outside the matrix with a :class:`~wits.errors.NotFoundError` naming the index.

    Examples
    --------
    >>> from wits.terrain.tiling import tile_matrix_set
    >>> tms = tile_matrix_set((0, 0, 512, 300), None, 1.0)
    >>> check_tile(tms, 1, 1, 1)
    >>> check_tile(tms, 1, 2, 0)
    Traceback (most recent call last):
    ...
    wits.errors.NotFoundError: x: tile x 2 is outside the matrix of zoom 1 (0..1)
    """
    if not tms.minzoom <= z <= tms.maxzoom:
        raise NotFoundError(f"zoom {z} is outside the tile matrix set ({tms.minzoom}..{tms.maxzoom})", field="z")
    matrix = tms.matrix(z)
    for name, value, size in (("x", x, matrix.matrixWidth), ("y", y, matrix.matrixHeight)):
        if not 0 <= value < size:
            raise NotFoundError(f"tile {name} {value} is outside the matrix of zoom {z} (0..{size - 1})", field=name)


def height_tile(reader, z: int, x: int, y: int) -> np.ndarray:
    """The 258 × 258 float32 heights of tile (z, x, y): its pixel centres plus a one-pixel border.

    Row 0 is north; NaN is nodata or outside the DEM. At ``height_zoom`` the
    samples are DEM cells (nearest, unresampled); coarser zooms take the COG's
    AVERAGE overviews, finer zooms repeat cells.

    Parameters
    ----------
    reader : rio_tiler.io.Reader
        An open reader of ``dem.tif`` with the terrain's TileMatrixSet.
    z, x, y : int
        The tile; outside the matrix raises :class:`~wits.errors.NotFoundError`.

    Examples
    --------
    >>> with pool.reader(dem_path, tms) as r:  # doctest: +SKIP
    ...     height_tile(r, tms.maxzoom, 0, 0).shape
    (258, 258)
    """
    check_tile(reader.tms, z, x, y)
    # Nearest at every zoom: at a coarser zoom GDAL reads the overview of exactly the zoom's
    # resolution (built with AVERAGE) 1:1, so its pixels come unchanged; finer zooms repeat
    # cells. (GDAL's "average" through the boundless window of an edge tile is shifted by
    # cells, so it is not used; zooms beyond the coarsest overview subsample it.)
    img = _tile(reader, z, x, y, buffer=1, indexes=1)
    heights = np.asarray(img.array.data[0], dtype="<f4")
    # Nodata of any value (and the fill outside the DEM) is NaN on the wire.
    heights[np.ma.getmaskarray(img.array)[0]] = np.nan
    return heights


def image_tile(reader, z: int, x: int, y: int, fmt: str) -> bytes:
    """Tile (z, x, y) of an 8-bit image COG, encoded as ``fmt`` (a key of :data:`FORMATS`).

    PNG and WebP carry the source's mask (nodata, alpha or mask band) as alpha,
    so the part of a tile outside the data is transparent; JPEG has no alpha.

    Examples
    --------
    >>> with pool.reader(hillshade_path, tms) as r:  # doctest: +SKIP
    ...     image_tile(r, 0, 0, 0, "png")[:4]
    b'\\x89PNG'
    """
    check_tile(reader.tms, z, x, y)
    if fmt not in FORMATS:
        raise NotFoundError(f"format must be one of {sorted(FORMATS)}, got {fmt!r}", field="format")
    img = _tile(reader, z, x, y)
    driver = FORMATS[fmt][0]
    # zlib level 1: a 256² PNG in ~5 ms instead of ~50 ms at GDAL's default 6, ~5 % larger.
    options = {"quality": 90} if driver in ("JPEG", "WEBP") else {"zlevel": 1}
    return img.render(img_format=driver, add_mask=driver != "JPEG", **options)


def _tile(reader, z, x, y, **kwargs):
    from rio_tiler.errors import TileOutsideBounds

    try:
        img = reader.tile(x, y, z, **kwargs)
    except TileOutsideBounds:
        # Inside the matrix (checked) but beyond the data: an empty tile, not an error.
        return _empty(reader, z, x, y, **kwargs)
    _mask_outside(img, reader.bounds)
    return img


def _mask_outside(img, bounds) -> None:
    """Mask the samples whose centres lie outside the dataset's bounds.

    GDAL's boundless read of an overview (rasterio pads the window through a VRT)
    repeats the last row or column of the data into the first sample beyond it;
    a sample outside the data must be nodata, so it is masked by its centre here.
    """
    west, south, east, north = bounds
    left, bottom, right, top = img.bounds
    rows, cols = img.height, img.width
    xs = left + (np.arange(cols) + 0.5) * (right - left) / cols
    ys = top - (np.arange(rows) + 0.5) * (top - bottom) / rows
    outside = (ys[:, None] < south) | (ys[:, None] > north) | (xs[None, :] < west) | (xs[None, :] > east)
    if outside.any():
        img.array.mask = np.ma.getmaskarray(img.array) | outside[None, :, :]


def _empty(reader, z, x, y, buffer=0, indexes=None, **_read_options):
    from rio_tiler.models import ImageData

    size = reader.tms.matrix(z).tileWidth + 2 * int(buffer)
    bands = 1 if indexes is not None else len(_data_bands(reader.dataset))
    dtype = reader.dataset.dtypes[0]
    fill = np.nan if np.issubdtype(np.dtype(dtype), np.floating) else 0
    data = np.ma.MaskedArray(np.full((bands, size, size), fill, dtype=dtype), mask=True)
    return ImageData(data, bounds=reader.tms.xy_bounds(x, y, z), crs=reader.tms.rasterio_crs)


def _data_bands(dataset):
    from rio_tiler.utils import non_alpha_indexes

    return non_alpha_indexes(dataset)


class TileCache:
    """Encoded tiles by key, least recently used dropped first, within a byte budget.

    A tile of a version never changes, and neighbouring views (several browsers on one
    terrain, the 2D and the 3D view) ask for the same tiles: a hit costs no read and no encoding.

    Examples
    --------
    >>> cache = TileCache(max_bytes=10)
    >>> cache.get("a", lambda: b"12345"), cache.get("a", lambda: b"other")
    (b'12345', b'12345')
    """

    def __init__(self, max_bytes: int = 64 << 20):
        self.max_bytes, self.size = max_bytes, 0
        self._items: OrderedDict[str, bytes] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: str, make) -> bytes:
        with self._lock:
            data = self._items.get(key)
            if data is not None:
                self._items.move_to_end(key)
                return data
        data = make()  # outside the lock: two first requests of one tile may both read it
        with self._lock:
            if key not in self._items:
                self._items[key] = data
                self.size += len(data)
            while self.size > self.max_bytes and self._items:
                self.size -= len(self._items.popitem(last=False)[1])
        return data


class ReaderPool:
    """Open rio-tiler readers per (path, TileMatrixSet), least recently used closed first.

    Parameters
    ----------
    files : int
        How many files stay open.
    per_file : int
        How many idle readers of one file are kept (one per thread that reads it at once).

    Examples
    --------
    >>> pool = ReaderPool(files=8)
    >>> with pool.reader("dem.tif", tms) as r:  # doctest: +SKIP
    ...     r.tile(0, 0, 0)
    """

    def __init__(self, files: int = 32, per_file: int = 4):
        self.files, self.per_file = files, per_file
        self._idle: OrderedDict[tuple, list] = OrderedDict()
        self._lock = threading.Lock()

    @contextlib.contextmanager
    def reader(self, path: str, tms, key=None):
        """Lend an open :class:`rio_tiler.io.Reader` of ``path``; ``key`` names the TMS (default its id)."""
        slot = (path, key if key is not None else id(tms))
        with self._lock:
            idle = self._idle.get(slot)
            reader = idle.pop() if idle else None
            if slot in self._idle:
                self._idle.move_to_end(slot)
        try:
            # Reads of /vsis3/ need the GDAL options too (credentials are used per request);
            # a local file needs none, and entering rasterio.Env costs ~2-4 ms a tile.
            with _gdal_env() if str(path).startswith("/vsi") else contextlib.nullcontext():
                if reader is None:
                    reader = _open(path, tms)
                yield reader
        except BaseException:
            if reader is not None:
                _close(reader)  # a reader whose read failed half-way is not lent again
            raise
        closing = []
        with self._lock:
            idle = self._idle.setdefault(slot, [])
            self._idle.move_to_end(slot)
            (idle if len(idle) < self.per_file else closing).append(reader)
            while len(self._idle) > self.files:
                closing.extend(self._idle.popitem(last=False)[1])
        for r in closing:
            _close(r)

    def close(self) -> None:
        """Close every idle reader (readers lent out close when given back to a full pool)."""
        with self._lock:
            items, self._idle = list(self._idle.values()), OrderedDict()
        for readers in items:
            for r in readers:
                _close(r)


def _gdal_env():
    """The GDAL options of :mod:`wits.terrain.sources` (S3 through /vsis3/), when that module has them."""
    import rasterio

    try:
        from .sources import gdal_env
    except ImportError:
        return rasterio.Env()
    return rasterio.Env(**gdal_env())


# rio-tiler's modules import each other in a cycle: two threads importing it at once (the first
# tile requests of a fresh server) can see a partially initialised rio_tiler.io, so the first
# import is made under a lock; later ones find it in sys.modules.
_IMPORT = threading.Lock()


def _open(path: str, tms):
    import warnings

    from .untrusted import open_raster

    with _IMPORT:
        from rio_tiler.errors import NoOverviewWarning
        from rio_tiler.io import Reader

    with warnings.catch_warnings():
        # A small prepared COG legitimately has no overviews.
        warnings.simplefilter("ignore", NoOverviewWarning)
        # The dataset is opened here, not by the Reader's own context: rasterio's dataset context
        # pushes a GDAL environment on the opening thread, and the pool may close it on another.
        # A referenced ortho is the source file itself (docs/tiles.md): opened as outside content.
        return Reader(path, dataset=open_raster(path, "ortho", field="ortho"), tms=tms)


def _close(reader) -> None:
    reader.close()
    reader.dataset.close()
