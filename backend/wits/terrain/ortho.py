"""The orthoimage of a terrain as a COG in the DEM's CRS: checked, then referenced or converted by GDAL.

The conversion is one GDAL COG copy (all CPUs, a 512 MB block cache); pixels never pass through
numpy. An ortho in another CRS is copied through a :class:`rasterio.vrt.WarpedVRT` into the DEM's.
An ortho that already is a tiled COG with overviews in the DEM's CRS is referenced, not copied.
"""
from __future__ import annotations

import math
import os
import warnings
from pathlib import Path

from ..errors import TerrainError
from .untrusted import open_raster


def _open(path: str):
    from rasterio.errors import NotGeoreferencedWarning

    with warnings.catch_warnings():
        # Said again below, clearly. Whether the file has a geotransform is read from the dataset (rasterio
        # gives an identity transform without one), never from recorded warnings: those are process-wide,
        # and another thread's (a tile of another terrain being encoded) would be taken for this file's.
        warnings.simplefilter("ignore", NotGeoreferencedWarning)
        src = open_raster(path, "ortho", field="ortho")
    if src.transform.is_identity:
        src.close()
        raise TerrainError(f"{Path(path).name}: the orthoimage has no georeferencing (no geotransform, no world "
                           "file)", field="ortho")
    return src


def is_usable_cog(src, dem_crs) -> bool:
    """True for a GeoTIFF laid out as a COG, tiled 256/512, with overviews, in ``dem_crs``.

    Examples
    --------
    >>> is_usable_cog(rasterio.open("ortho_cog.tif"), "EPSG:32633")  # doctest: +SKIP
    True
    """
    from rasterio.crs import CRS

    if src.driver != "GTiff" or src.crs is None or src.crs != CRS.from_user_input(dem_crs):
        return False
    layout = src.tags(ns="IMAGE_STRUCTURE").get("LAYOUT", "")
    blocks = set(src.block_shapes)
    block = next(iter(blocks)) if len(blocks) == 1 else None
    # Overviews down to one block: none are needed when the image fits in one.
    return (layout.upper() == "COG" and block in ((256, 256), (512, 512))
            and (bool(src.overviews(1)) or max(src.height, src.width) <= block[0]))


def _options(src, warped: bool) -> dict:
    """COG creation options: JPEG (+ mask) for 8-bit grey/RGB, else lossless DEFLATE."""
    opts = {"BLOCKSIZE": 512, "OVERVIEWS": "AUTO", "OVERVIEW_RESAMPLING": "AVERAGE", "BIGTIFF": "IF_SAFER",
            "NUM_THREADS": "ALL_CPUS"}
    colour = src.count - (1 if src.count in (2, 4) else 0)
    if set(src.dtypes) == {"uint8"} and colour in (1, 3) and src.colorinterp[0].name != "palette":
        opts.update(COMPRESS="JPEG", QUALITY=90)
    else:
        opts.update(COMPRESS="DEFLATE", PREDICTOR="YES")
    return opts


def _overlaps(src, terrain, dem_crs) -> tuple[float, ...]:
    """The ortho's bounds in the DEM's CRS; refuses an ortho that misses the DEM."""
    from rasterio.warp import transform_bounds

    bounds = tuple(src.bounds)
    if src.crs is not None and src.crs != dem_crs:
        try:
            bounds = transform_bounds(src.crs, dem_crs, *bounds, densify_pts=21)
        except Exception as exc:  # PROJ/GDAL refuse the transformation: say so, naming the input
            raise TerrainError(f"the orthoimage's CRS cannot be transformed into the DEM's ({str(exc)[:120]})",
                               field="ortho") from None
    x0, y0, x1, y1 = terrain.bounds
    if not all(math.isfinite(v) for v in bounds) or not (bounds[0] < x1 and bounds[2] > x0 and bounds[1] < y1
                                                         and bounds[3] > y0):
        raise TerrainError(f"the orthoimage (bounds {tuple(round(v, 3) for v in bounds)}) does not overlap the DEM "
                           f"(bounds {tuple(round(v, 3) for v in terrain.bounds)})", field="ortho")
    return bounds


def check_ortho(path: str, terrain) -> None:
    """Refuse (TerrainError, field ``ortho``) an ortho that is unreadable, unreferenced or off the DEM."""
    from rasterio.crs import CRS
    from rasterio.errors import RasterioError

    from .tiling import LOCAL_CRS_WKT

    try:
        with _open(path) as src:
            _overlaps(src, terrain, CRS.from_user_input(terrain.crs or LOCAL_CRS_WKT))
    except (RasterioError, OSError) as exc:
        raise TerrainError(f"{Path(path).name}: not an image wits can read ({str(exc).splitlines()[0][:160]})",
                           field="ortho") from None


def prepare_ortho(path, terrain, crs_wkt: str, tmp: Path) -> tuple[str, float, bool]:
    """``(entry, pixel size in the DEM's CRS, referenced)`` of the ortho for ``meta.json``.

    ``entry`` is ``"ortho.tif"`` (written into ``tmp``) or, when referenced, ``path`` itself.

    Examples
    --------
    >>> prepare_ortho("ortho.jp2", terrain, terrain.crs, Path("tiles/.v.part"))  # doctest: +SKIP
    ('ortho.tif', 0.25, False)
    """
    import rasterio.shutil
    from rasterio.crs import CRS
    from rasterio.enums import Resampling
    from rasterio.vrt import WarpedVRT

    path = os.fspath(path)
    dem_crs = CRS.from_user_input(crs_wkt)
    with _open(path) as src:
        _overlaps(src, terrain, dem_crs)
        if src.crs is None or terrain.crs is None or src.crs == dem_crs:
            res = float(min(abs(src.res[0]), abs(src.res[1])))
            if is_usable_cog(src, dem_crs):
                return path, res, True
            rasterio.shutil.copy(src, tmp / "ortho.tif.part", driver="COG", **_options(src, False))
        else:
            # Alpha marks what the warp did not cover, and becomes the COG's mask with JPEG.
            with WarpedVRT(src, crs=dem_crs, resampling=Resampling.bilinear, add_alpha=src.count in (1, 3),
                           warp_mem_limit=256, warp_extras={"NUM_THREADS": "ALL_CPUS"}) as vrt:
                res = float(min(abs(vrt.res[0]), abs(vrt.res[1])))
                rasterio.shutil.copy(vrt, tmp / "ortho.tif.part", driver="COG", **_options(vrt, True))
    os.replace(tmp / "ortho.tif.part", tmp / "ortho.tif")
    return "ortho.tif", res, False
