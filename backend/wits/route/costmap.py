"""The planning lattice: grid nodes in a corridor around the route, each with eight headings.

Every state (heading bucket, node) carries its hazard margin (docs/design.md §6, the footprint turned to
that heading) and whether the rover's pose there is within all its limits. Heading matters: a
slope that is fine to climb straight up can roll the rover past its limits when crossed, and the
footprint's margin to a hazard depends on which way it points.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import binary_dilation, distance_transform_edt

HEADINGS_DEG = np.arange(8) * 45.0
# The grid step (dx, dy) of a move in each heading bucket: 0 = north (+y), 1 = north-east, ...
MOVES = np.array([(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)])


@dataclass(frozen=True, eq=False)
class CostMap:
    """States of the lattice; node ``(i, j)`` stands at ``(x0 + j * cell, y0 + i * cell)``.

    ``margin`` and ``pose_ok`` are ``(8, ny, nx)``; nodes outside the corridor have margin −inf.
    ``boundary`` marks corridor nodes next to terrain the corridor left out: a search whose
    reach never touches it would fail on any wider corridor too.
    """

    x0: float
    y0: float
    cell: float
    half_width: float
    inside: np.ndarray
    margin: np.ndarray
    pose_ok: np.ndarray
    boundary: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        return self.inside.shape

    @property
    def complete(self) -> bool:
        """The corridor holds every node of the terrain it could."""
        return not self.boundary.any()

    def xy(self, i, j) -> tuple[np.ndarray, np.ndarray]:
        """World position of nodes ``(i, j)``."""
        return self.x0 + np.asarray(j) * self.cell, self.y0 + np.asarray(i) * self.cell

    def corners(self, x: float, y: float) -> list[tuple[int, int]]:
        """The nodes of the grid cell holding ``(x, y)`` (the node itself if it is one), in the grid."""
        fj, fi = (x - self.x0) / self.cell, (y - self.y0) / self.cell
        ri, rj = round(fi), round(fj)
        if abs(fi - ri) < 1e-9 and abs(fj - rj) < 1e-9:
            cand = [(ri, rj)]
        else:
            i0, j0 = int(np.floor(fi)), int(np.floor(fj))
            cand = [(i0 + a, j0 + b) for a in (0, 1) for b in (0, 1)]
        ny, nx = self.shape
        return [(i, j) for i, j in cand if 0 <= i < ny and 0 <= j < nx and self.inside[i, j]]


def corridor_grid(segments: np.ndarray, anchor, cell: float, half_width: float, bounds):
    """Node origin, shape and corridor mask: nodes within ``half_width`` of any segment.

    ``segments`` is ``(m, 2, 2)``; the grid is aligned so that ``anchor`` is a node and
    clipped to the terrain's ``bounds``; also returns which nodes just outside the grid are
    still on the terrain (where a wider corridor would grow).
    """
    bx0, by0, bx1, by1 = bounds
    pts = segments.reshape(-1, 2)
    lo = np.maximum(pts.min(axis=0) - half_width, (bx0, by0))
    hi = np.minimum(pts.max(axis=0) + half_width, (bx1, by1))
    ax, ay = float(anchor[0]), float(anchor[1])
    x0 = ax - np.floor((ax - lo[0]) / cell + 1e-9) * cell
    y0 = ay - np.floor((ay - lo[1]) / cell + 1e-9) * cell
    nx = max(int(np.floor((hi[0] - x0) / cell + 1e-9)) + 1, 1)
    ny = max(int(np.floor((hi[1] - y0) / cell + 1e-9)) + 1, 1)
    # Distance to the route by a distance transform from the route drawn on the grid (half-cell
    # dots along each segment): exact to within a cell, and independent of the number of legs.
    marks = np.zeros((ny + 2, nx + 2), dtype=bool)
    for (xa, ya), (xb, yb) in segments:
        n = max(int(np.ceil(np.hypot(xb - xa, yb - ya) / (cell / 2))), 1) + 1
        t = np.linspace(0.0, 1.0, n)
        j = np.rint((xa + t * (xb - xa) - x0) / cell).astype(np.int64) + 1
        i = np.rint((ya + t * (yb - ya) - y0) / cell).astype(np.int64) + 1
        keep = (i >= 0) & (i < ny + 2) & (j >= 0) & (j < nx + 2)
        marks[i[keep], j[keep]] = True
    if not marks.any():
        marks[0, 0] = True  # a route wholly off the terrain: a corridor of nothing but its corner
    dist = distance_transform_edt(~marks) * cell
    near = dist <= half_width
    pi, pj = np.mgrid[-1:ny + 1, -1:nx + 1]
    px, py = x0 + pj * cell, y0 + pi * cell
    on_terrain = (px >= bx0) & (px <= bx1) & (py >= by0) & (py <= by1)
    inside = near[1:-1, 1:-1] & on_terrain[1:-1, 1:-1]
    padded = np.zeros_like(near)
    padded[1:-1, 1:-1] = inside
    growable = on_terrain & ~padded
    boundary = (binary_dilation(growable, structure=np.ones((3, 3), bool)) & padded)[1:-1, 1:-1]
    return float(x0), float(y0), inside, boundary


CHUNK_NODES = 50_000  # nodes solved at once: a progress step, and bounded temporaries


def build_costmap(checker, segments, anchor, cell: float, half_width: float, progress=None) -> CostMap:
    """Solve every corridor node at the eight headings: margins and pose flags.

    Parameters
    ----------
    checker : LegChecker
        Holds the terrain, rover, hazards and the plan's mode.
    segments : (m, 2, 2) array
        The legs the corridor follows.
    anchor : (x, y)
        A point that becomes a node (the drive's start).
    cell, half_width : float
        Grid spacing and corridor half-width [m].
    progress : callable, optional
        ``progress(fraction)`` after each chunk of nodes; what it raises ends the build.

    Examples
    --------
    >>> import numpy as np, wits
    >>> from wits.route.legs import LegChecker
    >>> flat = wits.Terrain.from_array(np.zeros((100, 100)), cell_size=0.1)
    >>> check = LegChecker(flat, wits.rovers.get("m2020"), [], 0.1, 1.0, "small_angle")
    >>> cm = build_costmap(check, np.array([[[3.0, 5.0], [7.0, 5.0]]]), (3.0, 5.0), 0.5, 1.0)
    >>> cm.shape, int(cm.inside.sum()), bool(cm.pose_ok[:, cm.inside].all())
    ((5, 13), 53, True)
    """
    segments = np.asarray(segments, dtype=np.float64).reshape(-1, 2, 2)
    x0, y0, inside, boundary = corridor_grid(segments, anchor, cell, half_width, checker.terrain.bounds)
    ii, jj = np.nonzero(inside)
    x, y = x0 + jj * cell, y0 + ii * cell
    margin = np.full((8,) + inside.shape, -np.inf)
    pose_ok = np.zeros((8,) + inside.shape, dtype=bool)
    # Margins far above the safe distance only need to be known as "far enough" for the move bound.
    for start in range(0, len(x), CHUNK_NODES):
        part = slice(start, start + CHUNK_NODES)
        m, ok = checker.states(x[None, part], y[None, part], HEADINGS_DEG[:, None],
                               slack=3.0 * cell + checker.turn_error45)
        margin[:, ii[part], jj[part]] = m
        pose_ok[:, ii[part], jj[part]] = ok
        if progress is not None:
            progress(min(1.0, (start + CHUNK_NODES) / len(x)))
    return CostMap(x0, y0, cell, half_width, inside, margin, pose_ok, boundary)
