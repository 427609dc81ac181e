"""``wits.repair_route``: a safe, within-limits path between a plan's start and goal, close to the shortest."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..terrain.grid import Terrain
from ..traverse.hazards import as_hazards
from ..traverse.path import as_waypoints, compass_heading
from ..traverse.drive import SimulationResult, checked_drive, simulate
from ..validation import finite_float, positive_float
from .blocked import unsafe_everywhere, what_blocks
from .costmap import build_costmap
from .legs import LegChecker
from .progress import Progress
from .search import Lattice
from .section import find_section
from .shorten import shorten, tighten

MAX_NODES = 300_000  # grid nodes a search may solve (eight poses each); beyond, the grid coarsens


@dataclass(frozen=True, eq=False)
class RepairResult:
    """What :func:`repair_route` proposes.

    ``ok`` with the new ``waypoints`` and their ``result`` (a ``wits.simulate`` of them: every
    sample safe, no flag, every turn safe); or not ``ok``, with ``blocked_at`` the place the
    route is blocked and ``message`` saying why. Lengths in metres (``length_m`` None when not ok).
    """

    ok: bool
    waypoints: list[tuple[float, float]]
    result: SimulationResult | None
    blocked_at: tuple[float, float] | None
    message: str
    length_m: float | None
    original_length_m: float


def all_good(result: SimulationResult) -> bool:
    """Every sample safe and within limits, every turn in place safe and within limits."""
    return bool((result.samples.hazard_class == "safe").all() and result.summary["violations"] == 0
                and all(t["class"] == "safe" and not t["flags"] for t in result.turns))


def default_grid(geometry, terrain: Terrain) -> float:
    """A sixth of the rover's footprint width, no finer than half a DEM cell."""
    return max(2.0 * geometry.footprint()[2] / 6.0, terrain.cell_size / 2.0)


def repair_route(terrain: Terrain, rover, waypoints, hazards=(), *, step: float = 0.05, safe_distance: float = 1.0,
                 collision_distance: float = 0.3, mode: str = "exact", keep_waypoints: bool = False,
                 grid_m: float | None = None, progress=None, start_heading_deg: float | None = None) -> RepairResult:
    """Propose a path from the first to the last waypoint that ``wits.simulate`` finds all safe.

    A least-cost search over a lattice of grid nodes × eight headings (hazard margins and poses
    solved at each), verified leg by leg and shortened to few waypoints; see docs/route.md.

    Parameters
    ----------
    terrain, rover, waypoints, hazards, step, safe_distance, collision_distance, mode, start_heading_deg
        As for :func:`wits.simulate` (the search leaves the start turning from ``start_heading_deg``).
    keep_waypoints : bool
        Pass through every intermediate waypoint too (each leg is repaired on its own).
    grid_m : float, optional
        Planning grid spacing [m]; default a sixth of the rover's width.
    progress : callable, optional
        ``progress(fraction)`` as the work goes: each leg, chunks of its cost map, and every batch
        of poses checked (at most ``legs.TICK_POSES`` between two calls, so a job's cancel lands
        within a fraction of a second in every stretch); what it raises ends the repair.

    Examples
    --------
    >>> import numpy as np, wits
    >>> flat = wits.Terrain.from_array(np.zeros((300, 300)), cell_size=0.1)
    >>> rock = [wits.Hazard(x=15, y=15, radius=2.0, comment="boulder")]
    >>> wits.simulate(flat, "m2020", [(5, 15), (25, 15)], rock, step=0.1).summary["worst_class"]
    'collision'
    >>> fix = wits.repair_route(flat, "m2020", [(5, 15), (25, 15)], rock, step=0.1)
    >>> fix.ok, fix.waypoints[0], fix.waypoints[-1], fix.result.summary["worst_class"]
    (True, (5.0, 15.0), (25.0, 15.0), 'safe')
    >>> 20.0 < fix.length_m < 24.0
    True
    """
    geometry, safe, collision = checked_drive(terrain, rover, mode, safe_distance, collision_distance)
    step = positive_float(step, "step")
    cell = default_grid(geometry, terrain) if grid_m is None else positive_float(grid_m, "grid_m")
    zones = [h if h.z is not None else h.model_copy(update={"z": terrain.height_at(h.x, h.y)})
             for h in as_hazards(hazards)]
    pts = as_waypoints(waypoints)
    original = float(np.hypot(*np.diff(pts, axis=0).T).sum())
    stops = pts if keep_waypoints else pts[[0, -1]]
    told = Progress(progress)
    checker = LegChecker(terrain, geometry, zones, step, safe, mode, tick=told.tick)

    def no_path(place, why: str) -> RepairResult:
        return RepairResult(False, [], None, (float(place[0]), float(place[1])), f"no safe path: {why}", None,
                            original)

    for k, point in enumerate(stops):
        why = unsafe_everywhere(checker, point)
        if why:
            name = "the start" if k == 0 else "the goal" if k == len(stops) - 1 else f"waypoint {k + 1}"
            return no_path(point, f"{name} ({point[0]:.1f}, {point[1]:.1f}) is {why}")

    corridor = np.concatenate([np.stack([pts[:-1], pts[1:]], axis=1), np.stack([stops[:-1], stops[1:]], axis=1)])
    route_m = float(np.hypot(*(corridor[:, 1] - corridor[:, 0]).T).sum())
    fx0, fx1, _ = geometry.footprint()
    half_width = max(10.0, 3.0 * (fx1 - fx0), 0.15 * float(np.hypot(*(stops[-1] - stops[0]))))
    lattice = None
    polyline, keep = [stops[0]], [True]
    heading_in = math.nan if start_heading_deg is None else finite_float(start_heading_deg, "start_heading_deg")
    told.step(0.05)
    share = 0.8 / (len(stops) - 1)  # of the whole, per leg: its cost map (most of it), then its search
    for k, (a, b) in enumerate(zip(stops[:-1], stops[1:])):
        begun = 0.05 + k * share
        told.stretch(begun, begun + 0.05 * share)  # the straight leg's check
        if checker.legs(a[None], b[None], [heading_in]).ok[0]:
            section = np.array([a, b])
        else:
            while True:
                if lattice is None:
                    cell = max(cell, _cell_for(terrain, route_m, half_width))
                    told.stretch(begun, begun + 0.7 * share)
                    costmap = build_costmap(checker, corridor, stops[0], cell, half_width,
                                            progress=lambda f, begun=begun: told.step(begun + 0.7 * share * f))
                    lattice = Lattice(costmap, safe, checker.turn_error45)
                told.stretch(begun + 0.7 * share, begun + share)  # the search and its verification
                found = find_section(lattice, checker, a, b, heading_in)
                if found.vertices is not None:
                    section = found.vertices
                    break
                if found.sealed or _too_wide(terrain, route_m, 2 * half_width, cell):
                    return _blocked(checker, lattice, found, a, b, half_width, no_path)
                half_width, lattice = 2 * half_width, None
        polyline.extend(section[1:])
        keep.extend([False] * (len(section) - 2) + [True])
        heading_in = float(compass_heading(*(section[-1] - section[-2])))
        told.step(begun + share)
    vertices = np.array(polyline)
    keep = np.array(keep)
    # The last stretch: shortening and tightening check legs and turns (poses at the plan's step:
    # 16 s of exact poses on a 250 m repair at 0.02 m once, without a progress step).
    told.stretch(0.85, 0.9)
    kept = shorten(checker, vertices, keep)
    final = tighten(checker, vertices[kept], keep[kept])
    told.step(0.9)
    for candidate in (final, vertices):  # the shortened path, else every verified vertex
        result = simulate(terrain, geometry, candidate, zones, step=step, safe_distance=safe,
                          collision_distance=collision, mode=mode, start_heading_deg=start_heading_deg)
        if all_good(result):
            return RepairResult(True, [(float(x), float(y)) for x, y in candidate], result, None, "",
                                result.summary["length_m"], original)
    return no_path(stops[-1], "the path found did not pass the simulation's checks")


def _cell_for(terrain: Terrain, route_m: float, half_width: float) -> float:
    """The finest grid spacing whose corridor stays within MAX_NODES."""
    return math.sqrt(_corridor_area(terrain, route_m, half_width) / MAX_NODES)


def _corridor_area(terrain: Terrain, route_m: float, half_width: float) -> float:
    x0, y0, x1, y1 = terrain.bounds
    return min(route_m * 2 * half_width + math.pi * half_width ** 2, (x1 - x0) * (y1 - y0))


def _too_wide(terrain: Terrain, route_m: float, half_width: float, cell: float) -> bool:
    return _corridor_area(terrain, route_m, half_width) / cell ** 2 > MAX_NODES


def _blocked(checker, lattice, found, a, b, half_width: float, no_path) -> RepairResult:
    """The no-path answer: the reachable place nearest the goal, and what stops the rover there."""
    where = f"from ({a[0]:.1f}, {a[1]:.1f}) to ({b[0]:.1f}, {b[1]:.1f})"
    if found.unverified:
        return no_path(b, f"{where}: no path found passed the checks between the grid's poses")
    reached = found.reached
    if reached is None or not reached.any():
        return no_path(a, f"{where}: the rover cannot leave ({a[0]:.1f}, {a[1]:.1f}) safely; "
                          f"{what_blocks(checker, a, b)}")
    i, j = np.nonzero(reached)
    x, y = lattice.cm.xy(i, j)
    k = int(np.argmin(np.hypot(x - b[0], y - b[1])))
    place = (float(x[k]), float(y[k]))
    gap = float(np.hypot(place[0] - b[0], place[1] - b[1]))
    scope = "" if found.sealed else f" within {half_width:.0f} m of the route"
    return no_path(place, f"{where}{scope}: the closest the rover gets is ({place[0]:.1f}, {place[1]:.1f}), "
                          f"{gap:.1f} m short; {what_blocks(checker, place, b)}")
