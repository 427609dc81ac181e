"""One section of a repaired route: search the lattice from a to b, then verify what was found.

The lattice only checks poses at its nodes and headings; what lies between (samples along a
move, headings within a turn) is verified afterwards with the real leg checks. Where a check
fails, the states responsible are forbidden and the search runs again, until the polyline found
passes leg by leg, turns included.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..traverse.path import compass_heading
from .search import Lattice

MAX_REFINE = 40     # searches per section before giving up on verifying one
RUN_SPLIT_M = 4.0   # straight runs are cut into legs this long, so shortcuts may end mid-run


@dataclass(frozen=True)
class Section:
    """A verified polyline from a to b, or (``vertices`` None) the nodes the search reached.

    ``sealed`` says a wider corridor could not help: the reach from a, or the reach back from
    b, never touched the corridor's edge (or there was nothing to start or end on).
    """

    vertices: np.ndarray | None
    reached: np.ndarray | None = None
    sealed: bool = True
    unverified: bool = False


def bucket(heading_deg: float) -> int:
    """The nearest of the eight lattice headings."""
    return int(round(heading_deg / 45.0)) % 8


def _ends(lat: Lattice, checker, point, heading_in: float, outgoing: bool):
    """States a section may start from (``outgoing``) or end on, with the leg joining each to ``point``.

    Returns ``[(state, node, extra_cost)]``. A node at the point itself needs no joining leg;
    other nodes of its cell join by a straight leg checked here (a start's with the turn onto it).
    """
    cm = lat.cm
    corners = cm.corners(*point)
    ok = lat.allowed()
    if len(corners) == 1 and np.allclose(cm.xy(*corners[0]), point, atol=1e-9, rtol=0):
        i, j = corners[0]
        heads = range(8) if (not outgoing or not np.isfinite(heading_in)) else [bucket(heading_in)]
        return [(int(lat.ids(d, i, j)), (i, j), 0.0) for d in heads if ok[d, i, j]]
    if not corners:
        return []
    nodes = np.array([cm.xy(i, j) for i, j in corners])
    p, q = (np.repeat([point], len(nodes), axis=0), nodes) if outgoing else (nodes, np.repeat([point], len(nodes), 0))
    report = checker.legs(p, q, np.full(len(nodes), heading_in if outgoing else np.nan))
    out = []
    for (i, j), (x, y), good in zip(corners, nodes, report.ok):
        if not good:
            continue
        d = bucket(float(compass_heading(x - point[0], y - point[1]) if outgoing
                         else compass_heading(point[0] - x, point[1] - y)))
        if ok[d, i, j]:
            out.append((int(lat.ids(d, i, j)), (i, j), float(np.hypot(x - point[0], y - point[1]))))
    return out


def _legs(lat: Lattice, a, b, states):
    """The polyline of a state path: joining leg, straight runs (cut to RUN_SPLIT_M), joining leg.

    Each leg comes with what to forbid if it fails: ("source",), ("grid", d, nodes) or ("target",).
    """
    cells = [lat.unravel(s) for s in states]
    split = max(int(RUN_SPLIT_M / lat.cm.cell), 1)
    runs = []  # (d, [nodes]) of consecutive moves in one heading
    for (d0, i0, j0), (d1, i1, j1) in zip(cells, cells[1:]):
        if (i0, j0) == (i1, j1):
            continue  # a turn in place
        if runs and runs[-1][0] == d1 and runs[-1][1][-1] == (i0, j0) and len(runs[-1][1]) <= split:
            runs[-1][1].append((i1, j1))
        else:
            runs.append((d1, [(i0, j0), (i1, j1)]))
    first, last = cells[0][1:], cells[-1][1:]
    points, kinds = [np.asarray(a, float)], []
    start = np.array(lat.cm.xy(*first), float)
    if not np.allclose(start, a, atol=1e-9, rtol=0):
        points.append(start)
        kinds.append(("source",))
    for d, nodes in runs:
        points.append(np.array(lat.cm.xy(*nodes[-1]), float))
        kinds.append(("grid", d, nodes))
    end = np.array(lat.cm.xy(*last), float)
    if not np.allclose(end, b, atol=1e-9, rtol=0):
        points.append(np.asarray(b, float))
        kinds.append(("target",))
    return np.array(points), kinds


def find_section(lat: Lattice, checker, a, b, heading_in: float) -> Section:
    """Search and verify a polyline from ``a`` to ``b``; the rover arrives at ``a`` heading ``heading_in``.

    ``heading_in`` is NaN where the drive starts at ``a``.
    """
    sources = _ends(lat, checker, a, heading_in, outgoing=True)
    targets = _ends(lat, checker, b, np.nan, outgoing=False)
    for _ in range(MAX_REFINE):
        found = lat.search([s for s, _, _ in sources], [(t, c) for t, _, c in targets])
        if found.states is None:
            return _no_path(lat, found.dist, [t for t, _, _ in targets], bool(sources and targets))
        points, kinds = _legs(lat, a, b, found.states)
        p, q = points[:-1], points[1:]
        d = q - p
        headings = compass_heading(d[:, 0], d[:, 1])
        report = checker.legs(p, q, np.concatenate([[heading_in], headings[:-1]]))
        if report.ok.all():
            return Section(points)
        changed = False
        for k in np.flatnonzero(~report.ok):
            kind = kinds[k]
            if kind[0] == "target":
                targets = [t for t in targets if t[0] != found.states[-1]]
                changed = True
                continue
            if kind[0] != "grid":
                continue  # a joining leg from the start was checked before the search
            _, heading, nodes = kind
            if report.turn_bad[k] and (k == 0 or kinds[k - 1][0] == "source"):
                sources = [s for s in sources if s[0] != found.states[0]]
                changed = True
                continue
            if report.turn_bad[k]:
                lat.forbid(heading, *nodes[0])
                changed = True
            xy = np.array([lat.cm.xy(i, j) for i, j in nodes])
            sel = report.bad_leg == k
            for x, y in zip(report.bad_x[sel], report.bad_y[sel]):
                lat.forbid(heading, *nodes[int(np.argmin(np.hypot(xy[:, 0] - x, xy[:, 1] - y)))])
                changed = True
        if not changed:
            break
    return Section(None, None, sealed=True, unverified=True)


def _no_path(lat: Lattice, dist, target_states, had_ends: bool) -> Section:
    reached = lat.reached(dist)
    if not had_ends or lat.cm.complete:
        return Section(None, reached, sealed=True)
    boundary = lat.cm.boundary
    sealed = not (reached & boundary).any() or not (lat.reach_back(target_states) & boundary).any()
    return Section(None, reached, sealed=sealed)
