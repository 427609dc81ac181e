"""Level-of-detail pyramid of a height raster, for a browser that shows terrain at several scales.

Level 0 is the raster itself; level ``k + 1`` halves level ``k`` (sides rounded up) by a NaN-aware
2×2 mean, until the level fits in one tile. Levels ≥ 1 are built lazily, in one streaming pass over
level 0 in row blocks (level 0 may be a windowed file read and is never held whole), then cached.

Geometry (docs/design.md §3): level-``k`` cell ``(i, j)`` covers level-0 rows ``[i·2**k, (i+1)·2**k)`` and
columns ``[j·2**k, (j+1)·2**k)`` intersected with the raster. Heights stay "at cell centres" of the
coarser grid: same origin (outer top-left corner), cell size × ``2**k`` (:meth:`Pyramid.cell_scale`).
A partial edge cell (odd sides) is still a full-size cell of that grid, so the grid may reach up to
``2**k - 1`` level-0 cells past the south/east edge; its value averages only the cells that exist
(their centroid is < half a coarse cell from its nominal centre). Each value is the mean of the
valid (non-NaN) cells among its up-to-4 children, NaN only if all are NaN: a mean of means, equal
to the footprint's plain mean when the footprint is whole and NaN-free.
"""
from __future__ import annotations

import threading
from numbers import Integral
from typing import Callable

import numpy as np

from ..errors import InputError, TerrainError

# A streaming block holds about this many cells (16 MB as float32; at most 1024 rows): big enough
# that numpy's per-call overhead vanishes, small enough that a build needs level 1 + a few blocks.
_BLOCK_CELLS = 1 << 22


def downsample(a: np.ndarray) -> np.ndarray:
    """NaN-aware 2×2 mean of a 2-D array, as float32 of shape ``(ceil(rows/2), ceil(cols/2))``.

    The last row/column block of an odd side has fewer cells and averages what it has; a block
    with no valid cell is NaN. No RuntimeWarning is ever raised (no ``nanmean``).

    Examples
    --------
    >>> downsample(np.array([[1.0, 3.0, 5.0], [np.nan, 5.0, np.nan]])).tolist()
    [[3.0, 5.0]]
    >>> downsample(np.full((2, 2), np.nan)).tolist()
    [[nan]]
    """
    a = _grid(a, "a")
    out = np.empty(((a.shape[0] + 1) // 2, (a.shape[1] + 1) // 2), np.float32)
    _halve(a, out)
    return out


def _grid(z, field: str) -> np.ndarray:
    z = np.asarray(z)
    if z.ndim != 2 or z.size == 0 or z.dtype.kind not in "fiu":
        raise InputError(f"must be a non-empty 2-D numeric array, got {z.dtype} {z.shape}",
                         field=field)
    return z


def _halve(a: np.ndarray, out: np.ndarray) -> None:
    """Write the NaN-aware 2×2 mean of ``a`` into ``out`` (already of the halved shape)."""
    r, c = a.shape
    hr, hc = out.shape
    # float64 input is averaged in float64 and rounded once; float32/int16 stay in float32.
    z = np.empty((2 * hr, 2 * hc), np.result_type(a.dtype, np.float32))
    z[:r, :c] = a
    # Odd sides are padded with NaN so one reshaping rule covers them: padding counts as invalid.
    z[r:] = z[:, c:] = np.nan
    # Zeros in place of NaN make plain sums possible; dividing by the count of valid cells then
    # gives the mean without nanmean (whose all-NaN warning would be an error in the tests).
    bad = np.isnan(z)
    z[bad] = 0
    ok = np.logical_not(bad, out=bad).view(np.uint8)
    s = z[0::2] + z[1::2]
    n = ok[0::2] + ok[1::2]
    s = s[:, 0::2] + s[:, 1::2]
    n = n[:, 0::2] + n[:, 1::2]
    out.fill(np.nan)
    np.divide(s, n, out=out, where=n > 0)


def _halve_stream(read: Callable[[int, int], np.ndarray], shape: tuple[int, int],
                  block_rows: int) -> np.ndarray:
    """The halved level of a ``shape`` raster read in even row blocks, as float32."""
    rows, cols = shape
    out = np.empty(((rows + 1) // 2, (cols + 1) // 2), np.float32)
    # Blocks start on even rows, so no 2×2 group straddles two blocks.
    for r0 in range(0, rows, block_rows):
        r1 = min(r0 + block_rows, rows)
        _halve(read(r0, r1), out[r0 // 2:(r1 + 1) // 2])
    return out


def _int(value, field: str, lo: int, hi: int) -> int:
    """``value`` as an int in ``[lo, hi]``, refusing bools, floats and out-of-range values."""
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise InputError(f"must be an integer, got {value!r}", field=field)
    if not lo <= value <= hi:
        raise InputError(f"must be in [{lo}, {hi}], got {value}", field=field)
    return int(value)


class Pyramid:
    """Level-of-detail pyramid of a height raster (row 0 north, NaN = nodata).

    Parameters
    ----------
    shape : (int, int)
        Rows and columns of level 0.
    read_rows : callable ``(r0, r1) -> array``
        Level-0 rows ``[r0, r1)`` as a 2-D float array of shape ``(r1 - r0, cols)``, NaN for
        nodata; may be a windowed file read. It is never asked for more than ``block_rows`` rows.
    tile_size : int, default 256
        Side of a square tile; a power of two in [16, 4096].
    block_rows : int, optional
        Rows per ``read_rows`` call (even, ≥ 2). Default: about 4 M cells per block, at most 1024.

    Examples
    --------
    >>> p = Pyramid.from_array(np.arange(40 * 20, dtype=float).reshape(40, 20), tile_size=16)
    >>> p.n_levels, [p.shape_of(k) for k in range(p.n_levels)]
    (3, [(40, 20), (20, 10), (10, 5)])
    >>> p.tiles_of(0), p.cell_scale(2), p.tile(1, 1, 0).shape
    ((3, 2), 4, (16, 16))
    >>> float(p.coarsest()[0, 0])  # mean of level-0 rows 0..3, columns 0..3
    31.5
    """

    def __init__(self, shape: tuple[int, int], read_rows: Callable[[int, int], np.ndarray], *,
                 tile_size: int = 256, block_rows: int | None = None):
        if not isinstance(shape, (tuple, list)) or len(shape) != 2:
            raise InputError(f"must be (rows, cols), got {shape!r}", field="shape")
        rows, cols = (_int(n, "shape", 1, 2**31) for n in shape)
        if not callable(read_rows):
            raise InputError("must be a callable (r0, r1) -> rows", field="read_rows")
        tile_size = _int(tile_size, "tile_size", 16, 4096)
        if tile_size & (tile_size - 1):
            raise InputError(f"must be a power of two, got {tile_size}", field="tile_size")
        if block_rows is None:
            block_rows = max(2, min(1024, _BLOCK_CELLS // cols) // 2 * 2)
        elif _int(block_rows, "block_rows", 2, 2**31) % 2:
            raise InputError(f"must be even, got {block_rows}", field="block_rows")
        self._shape, self._read_rows = (rows, cols), read_rows
        self._tile_size, self._block_rows = tile_size, int(block_rows)
        self._shapes = [self._shape]
        while max(self._shapes[-1]) > tile_size:
            h, w = self._shapes[-1]
            self._shapes.append(((h + 1) // 2, (w + 1) // 2))
        self._levels: list[np.ndarray] | None = None  # levels 1.. once built
        self._lock = threading.Lock()  # a web server may ask for tiles from several threads

    @classmethod
    def from_array(cls, z: np.ndarray, *, tile_size: int = 256,
                   block_rows: int | None = None) -> "Pyramid":
        """Pyramid of an in-memory (or memory-mapped) 2-D array, which is not copied.

        Levels ≥ 1 are cached on first use, so edits to ``z`` after that reach level 0 only.

        Examples
        --------
        >>> Pyramid.from_array(np.ones((300, 10))).n_levels
        2
        """
        z = _grid(z, "z")
        return cls(z.shape, lambda r0, r1: z[r0:r1], tile_size=tile_size, block_rows=block_rows)

    # -- geometry ----------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        """Rows and columns of level 0."""
        return self._shape

    @property
    def tile_size(self) -> int:
        """Side of a square tile in cells."""
        return self._tile_size

    @property
    def block_rows(self) -> int:
        """Most rows ever requested from ``read_rows`` in one call."""
        return self._block_rows

    @property
    def n_levels(self) -> int:
        """Number of levels; the last is the first whose larger side is ≤ ``tile_size``."""
        return len(self._shapes)

    def _level(self, level) -> int:
        return _int(level, "level", 0, self.n_levels - 1)

    def shape_of(self, level: int) -> tuple[int, int]:
        """Rows and columns of ``level`` (each side of level k+1 is ceil(side of level k / 2))."""
        return self._shapes[self._level(level)]

    def cell_scale(self, level: int) -> int:
        """``2**level``: a level-``k`` cell spans this many level-0 cells per axis."""
        return 2 ** self._level(level)

    def tiles_of(self, level: int) -> tuple[int, int]:
        """Number of tile rows and columns covering ``level``."""
        h, w = self.shape_of(level)
        return -(-h // self._tile_size), -(-w // self._tile_size)

    # -- data --------------------------------------------------------------
    def _read(self, r0: int, r1: int) -> np.ndarray:
        """Level-0 rows ``[r0, r1)`` from ``read_rows``, checked for shape."""
        a = np.asarray(self._read_rows(r0, r1))
        if a.shape != (r1 - r0, self._shape[1]) or a.dtype.kind not in "fiu":
            raise TerrainError(f"read_rows({r0}, {r1}) returned {a.dtype} {a.shape}, expected "
                               f"float ({r1 - r0}, {self._shape[1]})")
        return a

    def _rows0(self, r0: int, r1: int, c0: int, c1: int, out: np.ndarray) -> None:
        """Copy level-0 window ``[r0, r1) × [c0, c1)`` into ``out``, block by block."""
        for b0 in range(r0, r1, self._block_rows):
            b1 = min(b0 + self._block_rows, r1)
            out[b0 - r0:b1 - r0] = self._read(b0, b1)[:, c0:c1]

    def _built(self) -> list[np.ndarray]:
        """Levels 1.. (index k-1 holds level k), building them on first use."""
        with self._lock:
            if self._levels is None:
                levels: list[np.ndarray] = []
                if self.n_levels > 1:  # one streaming pass over level 0, the rest in memory
                    levels.append(_halve_stream(self._read, self._shape, self._block_rows))
                for k in range(2, self.n_levels):
                    prev = levels[-1]
                    levels.append(_halve_stream(lambda r0, r1: prev[r0:r1], prev.shape,
                                                self._block_rows))
                for lv in levels:  # shared by every caller: keep them from being edited
                    lv.flags.writeable = False
                self._levels = levels
            return self._levels

    def save(self, folder) -> list:
        """Write levels ≥ 1 as ``folder/level_{k}.npy`` (each via a ``.part`` name); returns the paths.

        Examples
        --------
        >>> import tempfile
        >>> [p.name for p in Pyramid.from_array(np.ones((300, 10))).save(tempfile.mkdtemp())]
        ['level_1.npy']
        """
        import os
        from pathlib import Path

        folder, paths = Path(folder), []
        for k, lv in enumerate(self._built(), start=1):
            path = folder / f"level_{k}.npy"
            with open(path.with_name(path.name + ".part"), "wb") as out:
                np.save(out, lv)
            os.replace(path.with_name(path.name + ".part"), path)
            paths.append(path)
        return paths

    def load(self, folder) -> bool:
        """Use the levels ≥ 1 saved in ``folder`` (memory-mapped, read-only) instead of building them.

        Returns False, changing nothing, unless every level file is there with this pyramid's shapes.

        Examples
        --------
        >>> import tempfile
        >>> d = tempfile.mkdtemp(); _ = Pyramid.from_array(np.ones((300, 10))).save(d)
        >>> p = Pyramid.from_array(np.zeros((300, 10))); p.load(d), float(p.level(1)[0, 0])
        (True, 1.0)
        """
        from pathlib import Path

        levels = []
        for k in range(1, self.n_levels):
            path = Path(folder) / f"level_{k}.npy"
            try:
                lv = np.load(path, mmap_mode="r")
            except (OSError, ValueError):
                return False
            if lv.shape != self._shapes[k] or lv.dtype != np.float32:
                return False
            levels.append(lv)
        with self._lock:
            self._levels = levels
        return True

    def level(self, level: int) -> np.ndarray:
        """The whole of ``level`` as float32.

        Levels ≥ 1 are the cached, read-only arrays. Level 0 is a fresh copy read through
        ``read_rows``: avoid it for big rasters and use :meth:`tile` instead.
        """
        level = self._level(level)
        if level:
            return self._built()[level - 1]
        out = np.empty(self._shape, np.float32)
        self._rows0(0, self._shape[0], 0, self._shape[1], out)
        return out

    def coarsest(self) -> np.ndarray:
        """The smallest level, ``level(n_levels - 1)``: at most ``tile_size`` on each side."""
        return self.level(self.n_levels - 1)

    def tile(self, level: int, row: int, col: int) -> np.ndarray:
        """Tile ``(row, col)`` of ``level``: ``(tile_size, tile_size)`` float32, NaN past the edge.

        Tile ``(row, col)`` holds cells ``[row·t, (row+1)·t) × [col·t, (col+1)·t)`` of the level,
        ``t = tile_size``. A level-0 tile reads just its rows through ``read_rows``.

        Examples
        --------
        >>> t = Pyramid.from_array(np.ones((20, 3)), tile_size=16).tile(0, 1, 0)
        >>> t.shape, float(t[3, 2]), bool(np.isnan(t[4, 0])), bool(np.isnan(t[0, 3]))
        ((16, 16), 1.0, True, True)
        """
        level = self._level(level)
        n_rows, n_cols = self.tiles_of(level)
        row = _int(row, "row", 0, n_rows - 1)
        col = _int(col, "col", 0, n_cols - 1)
        (h, w), t = self._shapes[level], self._tile_size
        r0, c0 = row * t, col * t
        r1, c1 = min(r0 + t, h), min(c0 + t, w)
        out = np.full((t, t), np.nan, np.float32)
        if level:
            out[:r1 - r0, :c1 - c0] = self._built()[level - 1][r0:r1, c0:c1]
        else:
            self._rows0(r0, r1, c0, c1, out[:r1 - r0, :c1 - c0])
        return out


def pyramid_of(terrain, tile_size: int = 256) -> Pyramid:
    """The terrain's pyramid, made once (:meth:`wits.Terrain.pyramid`). A memory-mapped DEM's rows are
    read from its cache file with plain reads, so building it does not map the whole DEM into memory."""
    key = ("pyramid", tile_size)
    if key not in terrain._derived:
        z = terrain.z
        if isinstance(z, np.memmap):
            cols, name, base = z.shape[1], z.filename, z.offset

            def read_rows(r0, r1):
                flat = np.fromfile(name, dtype=np.float32, count=(r1 - r0) * cols, offset=base + r0 * cols * 4)
                return flat.reshape(r1 - r0, cols)

            terrain._derived[key] = Pyramid(z.shape, read_rows, tile_size=tile_size)
        else:
            terrain._derived[key] = Pyramid.from_array(z, tile_size=tile_size)
    return terrain._derived[key]
