"""The :class:`Terrain`: a height grid in a projected, metric world frame.

The class is the public face: its fields, its geometry, and the height at points. The work behind its
other methods lives in the modules named for it: making one (``constructors.py``), the surface's
derivatives (``surface.py``), moving-window maps (``filters.py``), crops (``cropping.py``), the
level-of-detail pyramid (``pyramid.py``) and the overhead view (``rendering.py``). They are imported
when first used, so ``import wits`` loads neither numba nor scipy.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import constructors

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
        return constructors.from_array(cls, z, cell_size, origin, nodata=nodata, crs=crs, metadata=metadata)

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
        return constructors.from_file(cls, path, ortho, band=band, cache_dir=cache_dir, memory_map=memory_map)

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
        return constructors.synthetic(cls, seed, size_m, cell_size, progress)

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
        from .sampling import read_only, sample_many  # numba: loaded on the first height query, not with the class

        sample_many(read_only(self.z), self.origin[0], self.origin[1], *self.resolution, xs, ys, out)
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
        from .surface import gradient

        return gradient(self, x, y)

    def slope(self, x, y) -> np.ndarray:
        """Slope angle in degrees at world points (NaN where undefined).

        Examples
        --------
        >>> xs = np.arange(10.0)
        >>> t = Terrain.from_array(np.tile(xs * 0.1, (10, 1)), cell_size=1.0)
        >>> round(float(t.slope(5.0, 5.0)), 3)
        5.711
        """
        from .surface import slope

        return slope(self, x, y)

    def normal(self, x, y) -> np.ndarray:
        """Unit upward surface normals, shape ``(..., 3)``."""
        from .surface import normal

        return normal(self, x, y)

    # -- derived maps, crops, pyramid and view (cached in _derived) ---------
    def local_max(self, window: int) -> np.ndarray:
        """Highest height within a ``window`` x ``window`` cell square around each cell.

        Cached per window. Nodata never raises the maximum; a square of only
        nodata stays NaN. The pose solver reads belly clearance from it, so a
        sparse belly grid still sees every rock under the belly.
        """
        from .filters import local_max

        return local_max(self, window)

    def local_relief(self, window: int, scale: float = 1.0) -> np.ndarray:
        """Largest height difference between each cell and any cell within the window.

        ``scale * max(local_max - z, z - local_min)``, NaN on nodata; cached.
        The pose solver reads wheel steps from it.
        """
        from .filters import local_relief

        return local_relief(self, window, scale)

    def crop_around(self, x_min, y_min, x_max, y_max, align: int = 256) -> "Terrain":
        """The part of the terrain covering a box, as an in-memory terrain.

        Edges are rounded out to multiples of ``align`` cells so that nearby
        boxes share one crop (cached, four at a time) with its derived maps.
        The whole terrain comes back when the box covers it.
        """
        from .cropping import crop_around

        return crop_around(self, x_min, y_min, x_max, y_max, align)

    def pyramid(self, tile_size: int = 256):
        """The level-of-detail pyramid of the heights (cached; see :class:`~wits.terrain.pyramid.Pyramid`).

        For a memory-mapped DEM the rows are read from its cache file with
        plain reads, so building the pyramid does not map the whole DEM into
        the process.
        """
        from .pyramid import pyramid_of

        return pyramid_of(self, tile_size)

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
        from .rendering import overhead_image

        return overhead_image(self, max_size)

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
