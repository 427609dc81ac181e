"""The TileMatrixSet of a terrain, in its own CRS (docs/tiles.md).

Every terrain gets one OGC TileMatrixSet (morecantile) whose matrices all start
at the DEM's origin ``(west, north)``; zoom ``height_zoom`` has exactly the
DEM's cell size, so a height tile at that zoom holds DEM cells unresampled, and
finer zooms (up to ``maxzoom``) reach the ortho's pixel size.

A terrain without a CRS (synthetic terrains, local metres) uses
:data:`LOCAL_CRS_WKT`: a GDAL ``LOCAL_CS`` in metres, east/north axes. It is an
engineering CRS: pyproj, GDAL and rio-tiler accept it, GeoTIFF keeps it, and no
transformation to or from it exists, so nothing is ever reprojected. The
prepared COGs of such a terrain must carry this same CRS so that rio-tiler sees
the dataset's CRS equal to the TileMatrixSet's and reads plain windows.
"""
from __future__ import annotations

import math

import morecantile
import pyproj
from morecantile.models import TileMatrix

from ..errors import InputError, TerrainError

TILE_SIZE = 256

#: The CRS of a terrain that has none: planar local metres, x east, y north.
LOCAL_CRS_WKT = ('LOCAL_CS["wits local metres",UNIT["metre",1,AUTHORITY["EPSG","9001"]],'
                 'AXIS["Easting",EAST],AXIS["Northing",NORTH]]')

# Relative slack when comparing sizes computed in floating point (bounds are
# sums of many cell sizes): a DEM of exactly 256 cells must not need zoom 1.
_EPS = 1e-9


def _extent(bounds) -> tuple[float, float]:
    west, south, east, north = (float(v) for v in bounds)
    width, height = east - west, north - south
    if not (math.isfinite(width) and math.isfinite(height)) or width <= 0 or height <= 0:
        raise InputError(f"bounds {tuple(bounds)} are not (west, south, east, north) with west < east, "
                         "south < north", field="bounds")
    return width, height


def zoom_levels(bounds, cell_size: float, ortho_res: float | None = None) -> tuple[int, int, int]:
    """``(minzoom, maxzoom, height_zoom)`` of a terrain's TileMatrixSet.

    ``height_zoom`` is the smallest zoom count such that one 256-pixel tile at the
    resolution ``cell_size * 2**height_zoom`` covers the whole DEM (that zoom is
    0); ``maxzoom = height_zoom + k`` with the smallest ``k >= 0`` that makes
    ``cell_size / 2**k <= ortho_res``.

    Parameters
    ----------
    bounds : (west, south, east, north)
        The DEM's outer bounds in its CRS (metres).
    cell_size : float
        The DEM's cell size (metres; square cells).
    ortho_res : float, optional
        The ortho's pixel size in the DEM's CRS; None when there is no ortho.

    Examples
    --------
    >>> zoom_levels((0, 0, 348, 337), 1.0, 0.5)
    (0, 2, 1)
    >>> zoom_levels((0, 0, 256, 100), 1.0)
    (0, 0, 0)
    """
    width, height = _extent(bounds)
    cell_size = float(cell_size)
    if not math.isfinite(cell_size) or cell_size <= 0:
        raise InputError(f"cell_size must be > 0, got {cell_size}", field="cell_size")
    extent = max(width, height)
    height_zoom = 0
    while TILE_SIZE * cell_size * 2 ** height_zoom < extent * (1 - _EPS):
        height_zoom += 1
    k = 0
    if ortho_res is not None:
        ortho_res = float(ortho_res)
        if not math.isfinite(ortho_res) or ortho_res <= 0:
            raise InputError(f"ortho_res must be > 0, got {ortho_res}", field="ortho_res")
        while cell_size / 2 ** k > ortho_res * (1 + _EPS):
            k += 1
    return 0, height_zoom + k, height_zoom


def tile_matrix_set(bounds, crs_wkt: str | None, cell_size: float,
                    ortho_res: float | None = None) -> morecantile.TileMatrixSet:
    """The terrain's TileMatrixSet: origin at the DEM's (west, north), 256² tiles.

    Zoom ``z`` has the resolution ``cell_size * 2**(height_zoom - z)``; its
    matrix is ``ceil(extent / (256 * resolution))`` tiles wide and high. The
    geographic CRS morecantile uses for lon/lat is the CRS's own body (its
    geodetic CRS, Mars or Moon included), never WGS84.

    Parameters
    ----------
    bounds : (west, south, east, north)
        The DEM's outer bounds in its CRS.
    crs_wkt : str or None
        The DEM's projected CRS as WKT; None for :data:`LOCAL_CRS_WKT`.
    cell_size, ortho_res : float
        As for :func:`zoom_levels`.

    Examples
    --------
    >>> tms = tile_matrix_set((100, 0, 612, 300), None, 1.0)
    >>> tms.minzoom, tms.maxzoom, tms.matrix(1).matrixWidth, tms.matrix(1).matrixHeight
    (0, 1, 2, 2)
    >>> tuple(tms.xy_bounds(1, 0, 1))
    (356.0, 44.0, 612.0, 300.0)
    """
    minzoom, maxzoom, height_zoom = zoom_levels(bounds, cell_size, ortho_res)
    west, south, east, north = (float(v) for v in bounds)
    width, height = east - west, north - south
    try:
        crs = pyproj.CRS.from_wkt(crs_wkt or LOCAL_CRS_WKT)
    except pyproj.exceptions.CRSError as exc:
        raise TerrainError(f"the terrain's CRS is not valid WKT: {exc}", field="crs") from exc
    if crs.is_geographic:
        raise TerrainError("tiles need a projected CRS in metres, not a geographic one", field="crs")
    matrices = []
    for z in range(minzoom, maxzoom + 1):
        res = float(cell_size) * 2.0 ** (height_zoom - z)
        span = TILE_SIZE * res
        matrices.append(TileMatrix(
            id=str(z), cellSize=res,
            # OGC: scale = cell size (m) / 0.28 mm standard screen pixel.
            scaleDenominator=res / 0.28e-3,
            cornerOfOrigin="topLeft", pointOfOrigin=[west, north],
            tileWidth=TILE_SIZE, tileHeight=TILE_SIZE,
            matrixWidth=max(1, math.ceil(width / span * (1 - _EPS))),
            matrixHeight=max(1, math.ceil(height / span * (1 - _EPS)))))
    # The WKT goes in as PROJJSON: a non-Earth CRS has no authority code for a URI.
    tms = morecantile.TileMatrixSet(
        id="wits-terrain", title="wits terrain (own CRS)", crs={"wkt": crs.to_json_dict()},
        # Axis order is stated, so a CRS declared northing-first is still tiled x then y.
        orderedAxes=["E", "N"], tileMatrices=matrices)
    if crs.geodetic_crs is not None:
        tms.set_geographic_crs(crs.geodetic_crs)
    return tms
