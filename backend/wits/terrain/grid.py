"""The :class:`Terrain`: a height grid in a projected, metric world frame."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError, TerrainError
from ..validation import finite_array, finite_float, positive_float

# Olympus Mons rises 22 km; beyond 1000 km a value is a sentinel, not a height.
MAX_HEIGHT = 1e6


@dataclass(frozen=True, eq=False)
class Terrain:
    """A digital elevation model in the world frame of docs/design.md §3.

    Heights are metres at cell centres; row 0 is the northern edge (GDAL
    convention); ``origin`` is the outer corner of the top-left cell. Nodata
    cells are NaN. Build one with :meth:`from_array`, :meth:`synthetic` or
    (for files) :meth:`open`.

    Examples
    --------
    >>> import numpy as np, wits
    >>> t = wits.Terrain.from_array(np.zeros((3, 4)), cell_size=1.0, origin=(0.0, 3.0))
    >>> t.bounds
    (0.0, 0.0, 4.0, 3.0)
    >>> float(t.height(1.5, 1.5))
    0.0
    """

    z: np.ndarray
    origin: tuple[float, float]
    resolution: tuple[float, float]
    crs: str | None = None
    metadata: dict[str, Any] = field(default_factory=dict)
    features: Any = None  # ground truth of a synthetic terrain (craters, rocks)
    _derived: dict = field(default_factory=dict, repr=False, compare=False)

    # -- construction -----------------------------------------------------
    @classmethod
    def from_array(cls, z, cell_size, origin=None, *, nodata=None, crs=None, metadata=None):
        """Wrap a 2-D array of heights.

        Parameters
        ----------
        z : array_like, shape (rows, cols)
            Heights in metres at cell centres, row 0 = north.
        cell_size : float or (float, float)
            Cell width (x) and height (y) in metres.
        origin : (float, float), optional
            ``(x_west, y_north)`` of the outer top-left corner. Defaults to
            ``(0, rows * cell_height)`` so the terrain spans x, y >= 0.
        nodata : float, optional
            Value that marks missing cells (they become NaN).
        crs : str, optional
            WKT (or any string) naming the projected CRS.

        Examples
        --------
        >>> t = Terrain.from_array([[1.0, 2.0], [3.0, 4.0]], cell_size=0.5)
        >>> t.shape, t.cell_size
        ((2, 2), 0.5)
        """
        try:
            arr = np.array(z, dtype=np.float64, copy=True)
        except (TypeError, ValueError, OverflowError):
            raise InputError("heights must be a regular 2-D array of numbers", field="z") from None
        if arr.ndim != 2 or arr.shape[0] < 1 or arr.shape[1] < 1:
            raise InputError(f"heights must be a 2-D array, got shape {arr.shape}", field="z")
        if nodata is not None:
            arr[arr == finite_float(nodata, "nodata")] = np.nan
        arr[np.isinf(arr)] = np.nan
        if not np.isfinite(arr).any():
            raise TerrainError("the terrain has no valid cell (all nodata)", field="z")
        worst = float(np.nanmax(np.abs(arr)))
        if worst > MAX_HEIGHT:
            raise InputError(f"a height of {worst:g} m is not a height (an undeclared nodata value? pass nodata=)",
                             field="z")
        dx, dy = _resolution(cell_size)
        if origin is None:
            origin = (0.0, arr.shape[0] * dy)
        ox, oy = (float(v) for v in finite_array(origin, "origin", shape=(2,), bound=1e9))
        return cls(
            z=np.ascontiguousarray(arr, dtype=np.float32),
            origin=(ox, oy),
            resolution=(dx, dy),
            crs=crs,
            metadata=dict(metadata or {}),
        )

    @classmethod
    def open(cls, path, ortho=None, *, band: int | None = None, cache_dir=None, memory_map: bool | None = None):
        """Open a DEM file: GeoTIFF/COG, PDS3 ``.IMG``/``.LBL``, PDS4 ``.xml``, ISIS3 ``.cub``.

        Nodata, ``MISSING_CONSTANT`` and ISIS special pixels become NaN. A
        projected CRS in metres is kept as is; a geographic one is reprojected
        onto an azimuthal equidistant frame centred on the DEM. Rasters over
        16 M cells (or any, with ``memory_map=True``) are memory-mapped from a
        cache (``WITS_CACHE_DIR``, default ``~/.cache/wits``). ``ortho`` names
        an orthoimage to drape.

        Raises :class:`wits.TerrainError` saying what is wrong with the file.

        Examples
        --------
        >>> t = Terrain.open("dtm.tif")                        # doctest: +SKIP
        >>> t.metadata["body"], t.cell_size                    # doctest: +SKIP
        ('Mars', 1.0)
        """
        from .io import open_dem

        dem = open_dem(path, band=band, cache_dir=cache_dir, memory_map=memory_map)
        terrain = cls(z=dem.z, origin=dem.origin, resolution=dem.resolution, crs=dem.crs, metadata=dem.metadata)
        terrain._derived["stats"] = dem.stats
        if ortho is not None:
            from .overhead import register_ortho

            # Refuse a bad orthoimage now, not when the view is first drawn.
            register_ortho(ortho, bounds=terrain.bounds, crs_wkt=terrain.crs, shape=(8, 8))
            terrain.metadata["ortho"] = str(ortho)
        return terrain

    @classmethod
    def synthetic(cls, seed: int = 0, size_m: float = 100.0, cell_size: float = 0.1, progress=None):
        """A deterministic Mars-like terrain: undulation, craters and rocks.

        The returned terrain's ``features`` holds the craters and rocks that
        were placed (the ground truth for hazard-detection tests).
        ``progress(fraction)`` is called as it is made (terrain.synthetic.generate).

        Examples
        --------
        >>> t = Terrain.synthetic(seed=1, size_m=20.0, cell_size=0.1)
        >>> t.shape
        (200, 200)
        """
        from .synthetic import generate

        z, features = generate(seed=seed, size_m=size_m, cell_size=cell_size, progress=progress)
        n = z.shape[0]
        return cls(
            z=np.ascontiguousarray(z, dtype=np.float32),
            origin=(0.0, n * float(cell_size)),
            resolution=(float(cell_size), float(cell_size)),
            crs=None,
            metadata={"source": f"synthetic(seed={seed}, size_m={size_m}, cell_size={cell_size})"},
            features=features,
        )

    # -- geometry ---------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        return self.z.shape

    @property
    def cell_size(self) -> float:
        """Nominal cell size in metres (the larger of the two resolutions)."""
        return max(self.resolution)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(x_min, y_min, x_max, y_max)`` of the outer cell edges."""
        (ox, oy), (dx, dy), (rows, cols) = self.origin, self.resolution, self.z.shape
        return (ox, oy - rows * dy, ox + cols * dx, oy)

    def _stats(self) -> dict:
        if "stats" not in self._derived:  # files set it while reading; arrays on first use
            from .io import height_stats

            self._derived["stats"] = height_stats(self.z)
        return self._derived["stats"]

    @property
    def valid_fraction(self) -> float:
        stats = self._stats()
        return stats["valid"] / stats["cells"]

    @property
    def z_range(self) -> tuple[float, float]:
        stats = self._stats()
        return stats["z_min"], stats["z_max"]

    @property
    def body(self) -> str | None:
        """``"Mars"``, ``"Moon"``, ``"Earth"`` when the CRS says, else None."""
        return self.metadata.get("body")

    def info(self) -> dict:
        """The metadata a scientist asks of a DEM first (``wits terrain info``)."""
        rows, cols = self.shape
        return {"source": self.metadata.get("source"), "driver": self.metadata.get("driver"),
                "body": self.body, "crs": self.crs, "shape": [rows, cols], "cell_size": list(self.resolution),
                "bounds": list(self.bounds), "z_range": list(self.z_range),
                "valid_fraction": self.valid_fraction,
                "reprojected": "reprojected_from" in self.metadata}

    # -- sampling ---------------------------------------------------------
    def height(self, x, y) -> np.ndarray:
        """Bilinear height at world points; NaN off the terrain or on nodata.

        Examples
        --------
        >>> t = Terrain.from_array([[0.0, 1.0], [0.0, 1.0]], cell_size=1.0)
        >>> t.height([0.5, 1.0, 9.0], [1.0, 1.0, 1.0]).tolist()
        [0.0, 0.5, nan]
        """
        xb, yb = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
        xs, ys = np.ascontiguousarray(xb).ravel(), np.ascontiguousarray(yb).ravel()
        out = np.empty(xs.size, dtype=np.float64)
        from .sampling import sample_many  # numba: loaded on the first height query, not with the class

        sample_many(self.z, self.origin[0], self.origin[1], *self.resolution, xs, ys, out)
        return out.reshape(xb.shape)

    def height_at(self, x: float, y: float) -> float | None:
        """The height at one point as a float, or None off the terrain or on nodata.

        Examples
        --------
        >>> t = Terrain.from_array([[2.0]], cell_size=1.0)
        >>> t.height_at(0.5, 0.5), t.height_at(5.0, 5.0)
        (2.0, None)
        """
        z = float(self.height(x, y))
        return z if np.isfinite(z) else None

    def gradient(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """``(dz/dx, dz/dy)`` by central differences one cell wide."""
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        hx, hy = self.resolution
        gx = (self.height(x + hx, y) - self.height(x - hx, y)) / (2 * hx)
        gy = (self.height(x, y + hy) - self.height(x, y - hy)) / (2 * hy)
        return gx, gy

    def slope(self, x, y) -> np.ndarray:
        """Slope angle in degrees at world points (NaN where undefined).

        Examples
        --------
        >>> xs = np.arange(10.0)
        >>> t = Terrain.from_array(np.tile(xs * 0.1, (10, 1)), cell_size=1.0)
        >>> round(float(t.slope(5.0, 5.0)), 3)
        5.711
        """
        gx, gy = self.gradient(x, y)
        return np.degrees(np.arctan(np.hypot(gx, gy)))

    def normal(self, x, y) -> np.ndarray:
        """Unit upward surface normals, shape ``(..., 3)``."""
        gx, gy = self.gradient(x, y)
        n = np.stack([-gx, -gy, np.ones_like(gx)], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def local_max(self, window: int) -> np.ndarray:
        """Highest height within a ``window`` x ``window`` cell square around each cell.

        Cached per window. Nodata never raises the maximum; a square of only
        nodata stays NaN. The pose solver reads belly clearance from it, so a
        sparse belly grid still sees every rock under the belly.
        """
        return self._filtered("max", window)

    def local_relief(self, window: int, scale: float = 1.0) -> np.ndarray:
        """Largest height difference between each cell and any cell within the window.

        ``scale * max(local_max - z, z - local_min)``, NaN on nodata; cached.
        The pose solver reads wheel steps from it.
        """
        key = ("relief", max(int(window), 1), float(scale))
        if key not in self._derived:
            relief = self._filtered("max", window) - self.z
            np.maximum(relief, self.z - self._filtered("min", window), out=relief)
            if scale != 1.0:
                relief *= np.float32(scale)
            self._derived[key] = relief
        return self._derived[key]

    def _filtered(self, kind: str, window: int) -> np.ndarray:
        window = max(int(window), 1)
        key = (kind, window)
        if key not in self._derived:
            from scipy.ndimage import maximum_filter, minimum_filter

            fill = -np.inf if kind == "max" else np.inf
            filt = maximum_filter if kind == "max" else minimum_filter
            out = filt(np.where(np.isnan(self.z), fill, self.z), size=window, mode="nearest")
            out[np.isinf(out)] = np.nan
            self._derived[key] = np.ascontiguousarray(out, dtype=np.float32)
        return self._derived[key]

    def crop_around(self, x_min, y_min, x_max, y_max, align: int = 256) -> "Terrain":
        """The part of the terrain covering a box, as an in-memory terrain.

        Edges are rounded out to multiples of ``align`` cells so that nearby
        boxes share one crop (cached, four at a time) with its derived maps.
        The whole terrain comes back when the box covers it.
        """
        (ox, oy), (dx, dy), (rows, cols) = self.origin, self.resolution, self.shape
        c0 = max(int(np.floor((x_min - ox) / dx / align)) * align, 0)
        c1 = min(int(np.ceil((x_max - ox) / dx / align)) * align, cols)
        r0 = max(int(np.floor((oy - y_max) / dy / align)) * align, 0)
        r1 = min(int(np.ceil((oy - y_min) / dy / align)) * align, rows)
        if (r0, r1, c0, c1) == (0, rows, 0, cols):
            return self
        r1, c1 = max(r1, r0 + 1), max(c1, c0 + 1)
        crops = self._derived.setdefault("crops", {})
        key = (r0, r1, c0, c1)
        if key not in crops:
            if len(crops) >= 4:
                crops.pop(next(iter(crops)))
            crops[key] = Terrain(z=np.ascontiguousarray(self.z[r0:r1, c0:c1]), origin=(ox + c0 * dx, oy - r0 * dy),
                                 resolution=self.resolution, crs=self.crs, metadata=self.metadata)
        return crops[key]

    def pyramid(self, tile_size: int = 256):
        """The level-of-detail pyramid of the heights (cached; see :class:`~wits.terrain.pyramid.Pyramid`).

        For a memory-mapped DEM the rows are read from its cache file with
        plain reads, so building the pyramid does not map the whole DEM into
        the process.
        """
        from .pyramid import Pyramid

        key = ("pyramid", tile_size)
        if key not in self._derived:
            z = self.z
            if isinstance(z, np.memmap):
                cols, name, base = z.shape[1], z.filename, z.offset

                def read_rows(r0, r1):
                    flat = np.fromfile(name, dtype=np.float32, count=(r1 - r0) * cols, offset=base + r0 * cols * 4)
                    return flat.reshape(r1 - r0, cols)

                self._derived[key] = Pyramid(z.shape, read_rows, tile_size=tile_size)
            else:
                self._derived[key] = Pyramid.from_array(z, tile_size=tile_size)
        return self._derived[key]

    def overhead_image(self, max_size: int = 4096) -> np.ndarray:
        """The overhead view: RGBA uint8, row 0 north, covering :attr:`bounds`.

        The orthoimage given to :meth:`open`, registered onto the DEM's
        extent at its own resolution (parts it does not cover transparent);
        without one, a hillshade in Mars tones synthesized from the heights.
        At most ``max_size`` pixels on the long side (coarser pyramid levels
        serve big DEMs). Cached.

        Examples
        --------
        >>> t = Terrain.synthetic(seed=1, size_m=20.0, cell_size=0.1)
        >>> t.overhead_image().shape
        (200, 200, 4)
        """
        key = ("overhead", int(max_size))
        if key not in self._derived:
            from .overhead import register_ortho, synthesize_overhead

            rows, cols = self.shape
            ortho = self.metadata.get("ortho")
            if ortho:
                factor = min(self.cell_size / _ortho_resolution(ortho, self.crs), max_size / max(rows, cols))
                factor = max(factor, 1.0 / max(rows, cols))
                shape = (max(int(round(rows * factor)), 1), max(int(round(cols * factor)), 1))
                image = register_ortho(ortho, bounds=self.bounds, crs_wkt=self.crs, shape=shape)
            else:
                pyramid = self.pyramid()
                level = next((k for k in range(pyramid.n_levels) if max(pyramid.shape_of(k)) <= max_size),
                             pyramid.n_levels - 1)
                scale = pyramid.cell_scale(level)
                z = self.z if level == 0 else pyramid.level(level)
                image = synthesize_overhead(np.asarray(z), (self.resolution[0] * scale, self.resolution[1] * scale))
            self._derived[key] = image
        return self._derived[key]

    @property
    def in_memory(self) -> bool:
        """False for a DEM memory-mapped from its cache file (see :meth:`open`)."""
        return not isinstance(self.z, np.memmap)

    def contains(self, x, y) -> np.ndarray:
        """True where the point lies on a valid part of the terrain."""
        return np.isfinite(self.height(x, y))

    def __repr__(self) -> str:
        rows, cols = self.shape
        return f"Terrain({rows}x{cols}, cell={self.cell_size:g} m, bounds={self.bounds})"


def _ortho_resolution(path, dem_crs) -> float:
    """The orthoimage's pixel size in DEM units (its own units when the CRSs differ)."""
    from .untrusted import open_raster

    with open_raster(path, "ortho", field="ortho") as ds:
        return float(min(abs(ds.res[0]), abs(ds.res[1])))


def _resolution(cell_size) -> tuple[float, float]:
    arr = np.atleast_1d(np.asarray(cell_size, dtype=np.float64))
    if arr.shape not in ((1,), (2,)):
        raise InputError("cell_size must be a number or a (dx, dy) pair", field="cell_size")
    dx = positive_float(arr[0], "cell_size")
    dy = positive_float(arr[-1], "cell_size")
    return dx, dy
