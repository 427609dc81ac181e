"""The terrain's CRS in exchanged files: naming it, comparing it, and longitude/latitude for KML.

Plans live in the terrain's projected CRS (metres). KML wants longitude and
latitude; they are taken on the projection's own body and datum (Mars 2000 for
a Mars DEM, WGS 84 for an Earth UTM zone), not forced onto the Earth.
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError

# The proj.4 parameters that describe the body's figure (sphere or ellipsoid) and datum.
_FIGURE = ("R", "a", "b", "rf", "f", "ellps", "datum", "towgs84", "pm")


def _crs(value):
    from rasterio.crs import CRS
    from rasterio.errors import CRSError

    try:
        return CRS.from_user_input(value)
    except CRSError as exc:
        raise InputError(f"not a coordinate reference system: {str(exc)[:200]}", field="crs") from None


def crs_member(crs: str | None) -> dict | None:
    """The GeoJSON (2008) ``crs`` member naming ``crs`` (WKT), or None for a terrain without one.

    Examples
    --------
    >>> crs_member("EPSG:32611")
    {'type': 'name', 'properties': {'name': 'EPSG:32611'}}
    >>> crs_member(None) is None
    True
    """
    return {"type": "name", "properties": {"name": crs}} if crs else None


def same_crs(a: str, b: str) -> bool:
    """Whether two CRS descriptions (WKT, ``EPSG:n``, an OGC URN) name the same system.

    Examples
    --------
    >>> same_crs("urn:ogc:def:crs:EPSG::32611", "EPSG:32611"), same_crs("EPSG:32611", "EPSG:32612")
    (True, False)
    """
    return _crs(a) == _crs(b)


def geographic_of(crs: str):
    """Longitude/latitude on the same body and datum as the projected ``crs`` (a rasterio CRS).

    Examples
    --------
    >>> geographic_of("EPSG:32611").to_dict()
    {'proj': 'longlat', 'datum': 'WGS84', 'no_defs': True}
    """
    from rasterio.crs import CRS

    figure = {k: v for k, v in _crs(crs).to_dict().items() if k in _FIGURE}
    if not figure:
        raise InputError("the terrain's CRS names no datum, ellipsoid or sphere: no longitude and latitude "
                         "can be given for it", field="crs")
    return CRS.from_dict({"proj": "longlat", **figure, "no_defs": True})


def to_lonlat(crs: str, x, y) -> tuple[np.ndarray, np.ndarray]:
    """Projected ``(x, y)`` in ``crs`` to degrees of longitude and latitude on its body.

    Examples
    --------
    >>> lon, lat = to_lonlat("EPSG:32611", [500000.0], [0.0])
    >>> float(lon[0]), float(lat[0])
    (-117.0, 0.0)
    """
    from rasterio.warp import transform

    x, y = np.asarray(x, dtype=float).ravel(), np.asarray(y, dtype=float).ravel()
    if x.size == 0:
        return x, y
    lon, lat = transform(_crs(crs), geographic_of(crs), x, y)
    return np.asarray(lon), np.asarray(lat)


def from_lonlat(crs: str, lon, lat) -> tuple[np.ndarray, np.ndarray]:
    """The inverse of :func:`to_lonlat`.

    Examples
    --------
    >>> x, y = from_lonlat("EPSG:32611", [-117.0], [0.0])
    >>> round(float(x[0]), 6), round(float(y[0]), 6)
    (500000.0, 0.0)
    """
    from rasterio.warp import transform

    lon, lat = np.asarray(lon, dtype=float).ravel(), np.asarray(lat, dtype=float).ravel()
    if lon.size == 0:
        return lon, lat
    x, y = transform(geographic_of(crs), _crs(crs), lon, lat)
    return np.asarray(x), np.asarray(y)
