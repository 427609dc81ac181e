"""``wits.detect_hazards``: suggested hazards from the DEM alone, and the maps behind them."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..rovers import resolve
from ..validation import finite_array
from .maps import Windows, block_measures, spans
from .suggest import Suggestion, suggest
from .thresholds import Thresholds, window_cells

MAX_WINDOW_CELLS = 1001
# Beyond this many hazardous cells (a quarter of an 8192² DEM) the suggestions say nothing
# a map would not, and their bookkeeping (24 bytes a cell) would pass 400 MB.
MAX_FLAGGED = 1 << 24
MEASURES = ("step_m", "slope_deg", "roughness_m", "rock_m")


@dataclass(frozen=True, eq=False)
class HazardMaps:
    """The per-cell measures over the analysed cells (float32, NaN on nodata) and the hazard mask.

    ``origin`` is ``(x_west, y_north)`` of the top-left analysed cell; rows run south.
    """

    step_m: np.ndarray
    slope_deg: np.ndarray
    roughness_m: np.ndarray
    rock_m: np.ndarray
    hazard: np.ndarray
    thresholds: Thresholds
    origin: tuple[float, float]
    resolution: tuple[float, float]


def detect_hazards(terrain, rover, *, step_m=None, slope_deg=None, roughness_m=None, rock_fraction=None,
                   window_m=None, region=None) -> list[Suggestion]:
    """Suggest hazards from the terrain: steps, slopes, rough ground and rocks.

    A cell is hazardous when the height range under a wheel-sized square
    exceeds ``step_m``, or the plane fitted over a rover-sized square
    (``window_m``) is steeper than ``slope_deg`` or leaves an RMS residual
    above ``roughness_m``, or the cell stands more than ``rock_fraction``
    wheel diameters above that plane. Connected hazardous cells become one
    :class:`~wits.detect.Suggestion` (regions wider than ``window_m`` are cut
    into rover-sized pieces). Every threshold left None comes from the
    rover (docs/detection.md). Nodata cells are never hazards.

    Parameters
    ----------
    terrain : wits.Terrain
    rover : str, dict or RoverGeometry
        A preset key or a geometry.
    step_m, slope_deg, roughness_m, rock_fraction, window_m : float, optional
        Override the rover's defaults; each must be finite and > 0.
    region : (x_min, y_min, x_max, y_max), optional
        Only look at the cells overlapping this box (inside the terrain).

    Returns
    -------
    list of Suggestion, most severe (largest ratio to its threshold) first.

    Examples
    --------
    >>> import numpy as np, wits
    >>> z = np.zeros((80, 80)); z[40:43, 40:43] = 0.4          # a 0.3 m wide, 0.4 m tall block
    >>> terrain = wits.Terrain.from_array(z, cell_size=0.1)
    >>> [s.comment for s in wits.detect_hazards(terrain, "m2020")]
    ['rock 0.40 m']
    >>> wits.detect_hazards(wits.Terrain.from_array(np.zeros((50, 50)), cell_size=0.1), "m2020")
    []
    """
    return find_hazards(terrain, rover, step_m=step_m, slope_deg=slope_deg, roughness_m=roughness_m,
                        rock_fraction=rock_fraction, window_m=window_m, region=region)[0]


def find_hazards(terrain, rover, *, step_m=None, slope_deg=None, roughness_m=None, rock_fraction=None,
                 window_m=None, region=None, limit=None, progress=None) -> tuple[list[Suggestion], int]:
    """:func:`detect_hazards` keeping only the ``limit`` most severe, and the count of all found.

    Thresholds far below the rover's can flag hundreds of thousands of regions on a small DEM;
    only the kept ones are made into :class:`~wits.detect.Suggestion` objects. ``progress(fraction)``,
    if given, is called after each band of tiles (a mission DEM has hundreds); what it raises ends
    the search.

    Examples
    --------
    >>> import numpy as np, wits
    >>> z = np.zeros((80, 80)); z[10, 10] = z[40, 40] = 0.4; z[70, 70] = 0.3
    >>> found, total = find_hazards(wits.Terrain.from_array(z, cell_size=0.1), "m2020", limit=2)
    >>> [s.comment for s in found], total
    (['rock 0.40 m', 'rock 0.40 m'], 3)
    """
    thresholds, windows, rect = _setup(terrain, rover, step_m, slope_deg, roughness_m, rock_fraction,
                                       window_m, region)
    mask, values, _ = _scan(terrain, thresholds, windows, rect, keep_maps=False, progress=progress)
    return suggest(mask, values, thresholds, _rect_origin(terrain, rect), terrain.resolution, terrain, limit)


def hazard_maps(terrain, rover, *, step_m=None, slope_deg=None, roughness_m=None, rock_fraction=None,
                window_m=None, region=None) -> HazardMaps:
    """The measures :func:`detect_hazards` thresholds, as maps (for inspection and debugging).

    Same arguments. The maps cover the analysed cells, so on a big DEM give a
    ``region``: four float32 maps of an 8192² DEM take 1 GB.

    Examples
    --------
    >>> import numpy as np, wits
    >>> x = np.arange(60) * 0.1
    >>> tilted = wits.Terrain.from_array(np.tile(x * np.tan(np.radians(35)), (60, 1)), cell_size=0.1)
    >>> maps = hazard_maps(tilted, "m2020")
    >>> round(float(np.nanmedian(maps.slope_deg)), 3), bool(maps.hazard.all())
    (35.0, True)
    """
    thresholds, windows, rect = _setup(terrain, rover, step_m, slope_deg, roughness_m, rock_fraction,
                                       window_m, region)
    mask, _, maps = _scan(terrain, thresholds, windows, rect, keep_maps=True)
    return HazardMaps(**maps, hazard=mask, thresholds=thresholds, origin=_rect_origin(terrain, rect),
                      resolution=terrain.resolution)


def _setup(terrain, rover, step_m, slope_deg, roughness_m, rock_fraction, window_m, region):
    geometry = resolve(rover)
    thresholds = Thresholds.for_rover(geometry, step_m=step_m, slope_deg=slope_deg, roughness_m=roughness_m,
                                      rock_fraction=rock_fraction, window_m=window_m)
    dx, dy = terrain.resolution
    plane = (window_cells(thresholds.window_m, dy), window_cells(thresholds.window_m, dx))
    if max(plane) > MAX_WINDOW_CELLS:
        raise InputError(f"{thresholds.window_m:g} m spans {max(plane)} cells of this terrain; at most "
                         f"{MAX_WINDOW_CELLS}", field="window_m")
    step = (window_cells(thresholds.wheel_window_m, dy), window_cells(thresholds.wheel_window_m, dx))
    return thresholds, Windows(plane=plane, step=step), cell_rect(terrain, region)


def cell_rect(terrain, region) -> tuple[int, int, int, int]:
    """``(r0, r1, c0, c1)``: the cells overlapping ``region`` (all of them for None).

    Raises :class:`wits.InputError` (field ``region``) for a box that is not
    four finite numbers, is empty or reaches outside the terrain.

    Examples
    --------
    >>> import numpy as np, wits
    >>> t = wits.Terrain.from_array(np.zeros((10, 20)), cell_size=0.5)   # x 0..10, y 0..5
    >>> cell_rect(t, None), cell_rect(t, (1.0, 0.0, 2.2, 1.0))
    ((0, 10, 0, 20), (8, 10, 2, 5))
    """
    rows, cols = terrain.shape
    if region is None:
        return 0, rows, 0, cols
    x0, y0, x1, y1 = (float(v) for v in finite_array(region, "region", shape=(4,)))
    if not (x0 < x1 and y0 < y1):
        raise InputError("must be [x_min, y_min, x_max, y_max] with x_min < x_max and y_min < y_max",
                         field="region")
    bx0, by0, bx1, by1 = terrain.bounds
    slack = 1e-6 * terrain.cell_size
    if x0 < bx0 - slack or y0 < by0 - slack or x1 > bx1 + slack or y1 > by1 + slack:
        raise InputError(f"must lie inside the terrain {list(terrain.bounds)}", field="region")
    (ox, oy), (dx, dy) = terrain.origin, terrain.resolution
    c0, c1 = max(math.floor((x0 - ox) / dx), 0), min(math.ceil((x1 - ox) / dx), cols)
    r0, r1 = max(math.floor((oy - y1) / dy), 0), min(math.ceil((oy - y0) / dy), rows)
    return r0, max(r1, r0 + 1), c0, max(c1, c0 + 1)


def _rect_origin(terrain, rect) -> tuple[float, float]:
    (ox, oy), (dx, dy) = terrain.origin, terrain.resolution
    return ox + rect[2] * dx, oy - rect[0] * dy


def _scan(terrain, thresholds, windows, rect, keep_maps, progress=None):
    """Measures tile by tile: the hazard mask, the measures at hazardous cells, optionally the maps.

    Tiles are read with a halo of half a window; each band of tiles is assembled before its
    hazardous cells are taken, so their measures come in row-major order across the whole box.
    """
    r0, r1, c0, c1 = rect
    rows, cols = terrain.shape
    halo_r, halo_c = windows.halo
    mask = np.zeros((r1 - r0, c1 - c0), dtype=bool)
    values = {m: [] for m in MEASURES}
    maps = {m: np.empty(mask.shape, np.float32) for m in MEASURES} if keep_maps else None
    flagged = 0
    for b0, b1 in spans(r0, r1, halo_r):
        band = {m: np.empty((b1 - b0, c1 - c0), np.float32) for m in MEASURES}
        top, bottom = max(b0 - halo_r, 0), min(b1 + halo_r, rows)
        for a0, a1 in spans(c0, c1, halo_c):
            left, right = max(a0 - halo_c, 0), min(a1 + halo_c, cols)
            tile = block_measures(np.asarray(terrain.z[top:bottom, left:right]), terrain.resolution, windows)
            for measure, a in tile.items():
                band[measure][:, a0 - c0:a1 - c0] = a[b0 - top:b1 - top, a0 - left:a1 - left]
            if progress is not None:  # after every tile: a band across a wide DEM is many seconds of tiles
                done = (b0 - r0) + (b1 - b0) * (a1 - c0) / max(c1 - c0, 1)
                progress(0.95 * done / max(r1 - r0, 1))
        hazard = np.zeros((b1 - b0, c1 - c0), dtype=bool)
        with np.errstate(invalid="ignore"):  # NaN compares False: nodata is never a hazard
            for measure in MEASURES:
                hazard |= band[measure] > getattr(thresholds, measure)
        mask[b0 - r0:b1 - r0] = hazard
        flagged += int(hazard.sum())
        if flagged > MAX_FLAGGED:
            raise InputError(f"over {MAX_FLAGGED:,} cells exceed the thresholds; raise them or give a "
                             "smaller region", field="region")
        for measure in MEASURES:
            values[measure].append(band[measure][hazard])
            if keep_maps:
                maps[measure][b0 - r0:b1 - r0] = band[measure]
        # (the regions are made from the mask after the last band: 0.95 to 1)
    return mask, {m: np.concatenate(values.pop(m)) for m in MEASURES}, maps  # one at a time: half the peak
