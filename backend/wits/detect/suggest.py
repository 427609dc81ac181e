"""Flagged cells to suggested hazards: one circle per connected region (big regions in rover-sized pieces)."""
from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict

from ..traverse.hazards import Hazard

# kind -> (measure, which is also the name of its threshold; how its value reads in a comment)
KINDS = {
    "rock": ("rock_m", "rock {:.2f} m"),
    "step": ("step_m", "step {:.2f} m"),
    "slope": ("slope_deg", "slope {:.0f}°"),
    "rough": ("roughness_m", "rough {:.2f} m"),
}
EIGHT_CONNECTED = np.ones((3, 3), dtype=bool)
CHUNK = 1 << 20  # flagged cells handled at once: bounds the temporaries on a big DEM


class Suggestion(BaseModel):
    """A suggested hazard: a circle around a region of hazardous cells, and why.

    Also the ``suggestions`` of ``POST /api/plans/{id}/detect`` and of ``wits.Client.detect``
    (one model for the engine, the API and the client).

    ``z`` is the terrain height at the centre (None on nodata); ``kind`` is
    the dominant reason (``"rock"``, ``"step"``, ``"slope"`` or ``"rough"``,
    the one exceeding its threshold by the largest factor) and ``value`` its
    largest value in the region (metres, or degrees for a slope); ``comment``
    names every reason that region exceeds, dominant first.

    Examples
    --------
    >>> s = Suggestion(x=3.0, y=4.0, z=0.5, radius=0.4, comment="rock 0.31 m", kind="rock", value=0.31)
    >>> s.hazard().comment, s.as_dict()["kind"]
    ('rock 0.31 m', 'rock')
    """

    model_config = ConfigDict(frozen=True)

    x: float
    y: float
    z: float | None
    radius: float
    comment: str
    kind: Literal["rock", "step", "slope", "rough"]
    value: float

    def hazard(self) -> Hazard:
        """This suggestion as an ordinary :class:`wits.Hazard` (what accepting it makes)."""
        return Hazard(x=self.x, y=self.y, z=self.z, radius=self.radius, comment=self.comment)

    def as_dict(self) -> dict:
        return self.model_dump()


def suggest(mask: np.ndarray, values: dict[str, np.ndarray], thresholds, origin, resolution, terrain,
            limit: int | None = None) -> tuple[list[Suggestion], int]:
    """Suggestions for the flagged cells of ``mask``, most severe first (at most ``limit`` of them),
    and how many there are in all.

    ``values[measure]`` holds that measure at the flagged cells in row-major
    order (``np.flatnonzero(mask)`` order); ``origin`` is ``(x_west, y_north)``
    of ``mask``'s top-left cell. Regions wider than a rover-sized circle
    (``thresholds.window_m``) are cut into pieces on a grid of that size, so
    a long scarp becomes a chain of local hazards rather than one huge circle.
    """
    cells = _Cells(mask, origin, resolution, thresholds.window_m)
    n = cells.regions
    if n == 0:
        return [], 0
    count, _, _, far, _ = _circles(cells, lambda region, tile: region, n)
    big = far > thresholds.window_m
    pieces = np.unique(np.concatenate([np.zeros(0, np.int64)] + [
        np.unique(region[big[region]].astype(np.int64) * cells.tiles + tile[big[region]])
        for _, region, tile, _, _ in cells.chunks()]))

    def group_of(region, tile):
        group = region.astype(np.int64)
        cut = big[region]
        group[cut] = n + np.searchsorted(pieces, group[cut] * cells.tiles + tile[cut])
        return group

    count, cx, cy, far, peaks = _circles(cells, group_of, n + pieces.size, values)
    kept = np.flatnonzero(count)  # the ids of regions that were cut up stay empty
    cx, cy, far = cx[kept], cy[kept], far[kept]
    peaks = {kind: peaks[measure][kept] for kind, (measure, _) in KINDS.items()}
    table = np.column_stack([peaks[kind] / getattr(thresholds, KINDS[kind][0]) for kind in KINDS])
    # Only the returned ones become objects: a window finer than the DEM's cells makes one per cell.
    order = np.argsort(-table.max(axis=1), kind="stable")[:limit]
    heights = terrain.height(cx[order], cy[order])
    half_cell = 0.5 * float(np.hypot(*resolution))  # a cell's square, not just its centre, lies inside
    names = list(KINDS)
    out = []
    for g, z in zip(order, heights):
        ranked = [names[k] for k in np.argsort(-table[g], kind="stable") if table[g, k] > 1.0]
        dominant = ranked[0] if ranked else names[int(np.argmax(table[g]))]
        comment = ", ".join(KINDS[k][1].format(peaks[k][g]) for k in (ranked or [dominant]))
        out.append(Suggestion(x=float(cx[g]), y=float(cy[g]), z=float(z) if np.isfinite(z) else None,
                              radius=float(far[g] + half_cell), comment=comment, kind=dominant,
                              value=float(peaks[dominant][g])))
    return out, int(kept.size)


class _Cells:
    """The flagged cells, walked in chunks so that temporaries stay small on a big DEM."""

    def __init__(self, mask, origin, resolution, piece_m):
        from scipy.ndimage import label  # scipy.ndimage: 0.3 s to import, not needed to read a Suggestion

        self.labels, self.regions = label(mask, structure=EIGHT_CONNECTED, output=np.int32)
        self.flat = np.flatnonzero(mask)
        self.cols = mask.shape[1]
        dx, dy = resolution
        # A piece smaller than a cell cuts no finer, and its tile count would overflow (5e-324 m: infinite).
        piece_m = max(piece_m, dx, dy)
        self.origin, self.resolution, self.piece = origin, resolution, piece_m
        self.tiles_per_row = int(mask.shape[1] * dx // piece_m) + 1
        self.tiles = self.tiles_per_row * (int(mask.shape[0] * dy // piece_m) + 1)

    def chunks(self):
        """``(slice, region, grid square, x, y)`` of each chunk of flagged cells."""
        (ox, oy), (dx, dy) = self.origin, self.resolution
        labels = self.labels.ravel()
        for start in range(0, self.flat.size, CHUNK):
            flat = self.flat[start:start + CHUNK]
            row, col = np.divmod(flat, self.cols)
            tile = (row * dy // self.piece).astype(np.int64) * self.tiles_per_row + \
                (col * dx // self.piece).astype(np.int64)
            yield (slice(start, start + flat.size), labels[flat] - 1, tile, ox + (col + 0.5) * dx,
                   oy - (row + 0.5) * dy)


def _circles(cells, group_of, count, values=None):
    """Per group: cell count, centroid, largest centroid-to-cell distance and (given ``values``) each
    measure's largest value."""
    n, sx, sy = np.zeros(count), np.zeros(count), np.zeros(count)
    for _, region, tile, x, y in cells.chunks():
        group = group_of(region, tile)
        n += np.bincount(group, minlength=count)
        sx += np.bincount(group, weights=x, minlength=count)
        sy += np.bincount(group, weights=y, minlength=count)
    with np.errstate(invalid="ignore", divide="ignore"):
        cx, cy = sx / n, sy / n
    far = np.zeros(count)
    peaks = {m: np.full(count, -np.inf) for m in (values or {})}
    for part, region, tile, x, y in cells.chunks():
        group = group_of(region, tile)
        np.maximum.at(far, group, np.hypot(x - cx[group], y - cy[group]))
        for measure, peak in peaks.items():
            np.fmax.at(peak, group, values[measure][part])  # fmax: a NaN measure never wins
    return n, cx, cy, far, peaks
