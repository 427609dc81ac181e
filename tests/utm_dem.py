"""A small real GeoTIFF in UTM zone 11N (EPSG:32611) on the equator at the zone's central meridian.

On the central meridian (easting 500 000 m) longitude is exactly −117°, and near
the equator latitude is northing / (k0 · a(1 − e²) · π/180) to far better than a
nanodegree: expectations computed by hand, not by the code under test.
"""
import math

import numpy as np

WEST, NORTH, CELL, SIZE = 499_980.0, 40.0, 0.5, 80  # bounds x 499 980 .. 500 020, y 0 .. 40
K0, A, F = 0.9996, 6_378_137.0, 1 / 298.257223563  # UTM scale on the central meridian; WGS 84 ellipsoid


def write_utm_dem(path) -> str:
    import rasterio
    from rasterio.transform import from_origin

    cols = np.arange(SIZE) * CELL
    z = np.tile(0.02 * cols, (SIZE, 1)).astype("float32")  # a gentle slope up to the east
    with rasterio.open(path, "w", driver="GTiff", width=SIZE, height=SIZE, count=1, dtype="float32",
                       crs="EPSG:32611", transform=from_origin(WEST, NORTH, CELL, CELL)) as ds:
        ds.write(z, 1)
    return str(path)


def latitude_on_central_meridian(northing):
    """Degrees of latitude at a small northing on the central meridian (meridian arc at the equator)."""
    e2 = F * (2 - F)
    return np.asarray(northing, dtype=float) / (K0 * A * (1 - e2) * math.pi / 180)
