"""Least-cost search over the state lattice (node × heading bucket) with scipy's Dijkstra.

A state is allowed when its margin is above the safe distance and its pose within limits.
Moves go one grid step in the state's heading; turns in place go one bucket (45°) either way.
A move is allowed when both ends are, and the margin bound along it holds: margin changes at
most 1 m per metre of travel, so every point of a move of length L keeps at least
``(m_a + m_b - L) / 2``. A turn's bound is the sweep error of 45° (the footprint's corners bulge
out between the two headings).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from .costmap import MOVES, CostMap

TURN_COST = 0.05  # metres per 45° turn in place: prefers straight runs, small against any detour


@dataclass(frozen=True)
class Found:
    """A search's answer: the states from a source to the best target (None if none is reachable),
    and the distance to every state (inf where unreachable)."""

    states: list[int] | None
    dist: np.ndarray


class Lattice:
    """The search graph of a :class:`CostMap`, with states the caller may forbid later.

    Examples
    --------
    >>> import numpy as np, wits
    >>> from wits.route.legs import LegChecker
    >>> from wits.route.costmap import build_costmap
    >>> flat = wits.Terrain.from_array(np.zeros((100, 100)), cell_size=0.1)
    >>> check = LegChecker(flat, wits.rovers.get("m2020"), [], 0.1, 1.0, "small_angle")
    >>> cm = build_costmap(check, np.array([[[3.0, 5.0], [7.0, 5.0]]]), (3.0, 5.0), 0.5, 1.0)
    >>> lat = Lattice(cm, 1.0, 0.1)
    >>> found = lat.search(lat.ids(2, 2, 2), [(lat.ids(2, 2, 10), 0.0)])  # east, (3, 5) → (7, 5)
    >>> round(float(found.dist[found.states[-1]]), 6)
    4.0
    """

    def __init__(self, cm: CostMap, safe_distance: float, turn_error: float):
        self.cm, self.safe, self.turn_error = cm, safe_distance, turn_error
        self.blocked = np.zeros(cm.margin.shape, dtype=bool)
        self._graph = None

    @property
    def size(self) -> int:
        return self.blocked.size

    def ids(self, d, i, j):
        """State ids of (heading bucket, row, column)."""
        return np.ravel_multi_index((d, i, j), self.blocked.shape)

    def unravel(self, state) -> tuple[int, int, int]:
        d, i, j = np.unravel_index(state, self.blocked.shape)
        return int(d), int(i), int(j)

    def allowed(self) -> np.ndarray:
        return self.cm.pose_ok & (self.cm.margin > self.safe) & ~self.blocked

    def forbid(self, d: int, i: int, j: int) -> None:
        """No way on from this state: its outgoing edges weigh infinity (scipy's Dijkstra never takes one)."""
        self.blocked[d, i, j] = True
        if self._graph is not None:
            s = int(self.ids(d, i, j))
            self._graph.data[self._graph.indptr[s]:self._graph.indptr[s + 1]] = np.inf

    def graph(self) -> csr_matrix:
        if self._graph is None:
            self._graph = self._build()
        return self._graph

    def _build(self) -> csr_matrix:
        ok, m, cell = self.allowed(), self.cm.margin, self.cm.cell
        _, ny, nx = ok.shape
        ids = np.arange(self.size).reshape(ok.shape)
        src, dst, weight = [], [], []
        for d, (dx, dy) in enumerate(MOVES):
            a = (slice(max(0, -dy), ny - max(0, dy)), slice(max(0, -dx), nx - max(0, dx)))
            b = (slice(max(0, dy), ny + min(0, dy)), slice(max(0, dx), nx + min(0, dx)))
            length = cell * float(np.hypot(dx, dy))
            with np.errstate(invalid="ignore"):  # inf + inf margins where there are no hazards
                keep = ok[d][a] & ok[d][b] & ((m[d][a] + m[d][b] - length) / 2 > self.safe)
            src.append(ids[d][a][keep])
            dst.append(ids[d][b][keep])
            weight.append(np.full(int(keep.sum()), length))
        for d in range(8):
            e = (d + 1) % 8
            keep = ok[d] & ok[e] & (np.minimum(m[d], m[e]) - self.turn_error > self.safe)
            for a, b in ((d, e), (e, d)):
                src.append(ids[a][keep])
                dst.append(ids[b][keep])
                weight.append(np.full(int(keep.sum()), TURN_COST))
        src, dst, weight = np.concatenate(src), np.concatenate(dst), np.concatenate(weight)
        return csr_matrix((weight, (src, dst)), shape=(self.size, self.size))

    def search(self, sources, targets) -> Found:
        """Shortest path from any of ``sources`` to the best of ``targets`` ``[(state, extra cost)]``."""
        sources = np.atleast_1d(np.asarray(sources, dtype=np.int64))
        if sources.size == 0:
            return Found(None, np.full(self.size, np.inf))
        dist, pred, _ = dijkstra(self.graph(), directed=True, indices=sources, min_only=True,
                                 return_predecessors=True)
        best, best_cost = None, np.inf
        for state, extra in targets:
            if dist[state] + extra < best_cost and not self.blocked.flat[state]:
                best, best_cost = int(state), dist[state] + extra
        if best is None:
            return Found(None, dist)
        states = [best]
        while pred[states[-1]] >= 0:
            states.append(int(pred[states[-1]]))
        return Found(states[::-1], dist)

    def reach_back(self, targets) -> np.ndarray:
        """Nodes from which some target state can be reached, (ny, nx)."""
        targets = np.atleast_1d(np.asarray(targets, dtype=np.int64))
        if targets.size == 0:
            return np.zeros(self.cm.shape, dtype=bool)
        dist = dijkstra(self.graph().T.tocsr(), directed=True, indices=targets, min_only=True)
        return np.isfinite(dist).reshape(self.blocked.shape).any(axis=0)

    def reached(self, dist: np.ndarray) -> np.ndarray:
        """Nodes some state of which a search reached, (ny, nx)."""
        return np.isfinite(dist).reshape(self.blocked.shape).any(axis=0)
