"""Straight legs and turns in place, checked many at once exactly the way ``wits.simulate`` checks them.

A leg is sampled like one leg of :func:`~wits.traverse.path.sample_path` (``ceil(L / step)`` equal
intervals, both ends, the leg's heading), so a path made of legs that pass here passes
``wits.simulate`` sample for sample. A turn in place at the leg's start is swept like
:func:`~wits.traverse.turns.check_turns` does, with the sampling bound at its largest
(``MAX_STEP_DEG``) so the check is never laxer than the simulation's.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ..rover.poses import solve_poses
from ..traverse.hazards import HazardIndex
from ..traverse.path import compass_heading
from ..traverse.turns import MAX_STEP_DEG, sweep_error, turn_angles

CHUNK_SAMPLES = 400_000  # samples checked per batch: bounds memory for long legs at a fine step
# Poses solved between two ticks of a checker that has one: the repair's progress steps, where a
# job's cancel lands (about 0.3 s of exact poses on one core here, 0.05 s of small-angle ones).
TICK_POSES = 50_000


@dataclass(frozen=True)
class LegReport:
    """Per leg: ``ok``; whether the turn at its start failed; and the failing straight samples.

    ``bad_leg``, ``bad_x``, ``bad_y`` list the straight samples that were unsafe or out of limits
    (their leg index and position), for the search to forbid the states there.
    """

    ok: np.ndarray
    turn_bad: np.ndarray
    bad_leg: np.ndarray
    bad_x: np.ndarray
    bad_y: np.ndarray


class LegChecker:
    """Checks legs against one terrain, rover, hazard set and the plan's settings.

    Parameters
    ----------
    terrain : Terrain
    geometry : RoverGeometry
    hazards : list of Hazard
    step, safe_distance : float
        As in ``wits.simulate``: a sample is good when its margin is above ``safe_distance``
        and its pose raises no flag.
    mode : {"small_angle", "exact"}
    tick : callable, optional
        ``tick(poses)`` after every batch of at most TICK_POSES poses solved; what it raises ends
        the check (a job's cancel). Without it, each check solves its poses at once.

    Examples
    --------
    >>> import numpy as np, wits
    >>> flat = wits.Terrain.from_array(np.zeros((200, 200)), cell_size=0.1)
    >>> check = LegChecker(flat, wits.rovers.get("m2020"), [wits.Hazard(x=10, y=10, radius=1)], 0.1, 1.0,
    ...                    "small_angle")
    >>> check.legs(np.array([[3.0, 10.0], [3.0, 4.0]]), np.array([[17.0, 10.0], [17.0, 4.0]])).ok.tolist()
    [False, True]
    """

    def __init__(self, terrain, geometry, hazards, step: float, safe_distance: float, mode: str, tick=None):
        self.terrain, self.geometry, self.step, self.safe, self.mode = terrain, geometry, step, safe_distance, mode
        self.tick = tick
        self.index = HazardIndex([h.x for h in hazards], [h.y for h in hazards], [h.radius for h in hazards])
        self.hazards = list(hazards)
        self.footprint = geometry.footprint()
        self.turn_error = sweep_error(self.footprint, MAX_STEP_DEG)
        self.turn_error45 = sweep_error(self.footprint, 45.0)  # between two of the lattice's headings
        fx0, fx1, fy = self.footprint
        self._reach = float(np.hypot(max(abs(fx0), abs(fx1)), fy))
        self._centres = cKDTree(np.array([(h.x, h.y) for h in hazards])) if hazards else None
        self._r_max = max((h.radius for h in hazards), default=0.0)

    def margins(self, x, y, heading_deg, slack: float = 0.0) -> np.ndarray:
        """Footprint margins (flat arrays), exact wherever they could be ``safe_distance + slack`` or less.

        Farther out a lower bound stands in (nearest centre − footprint reach − largest radius):
        it decides "safe" the same way, and spares the exact rectangle test for most of the map.
        """
        if self._centres is None:
            return np.full(x.size, np.inf)
        nearest, _ = self._centres.query(np.column_stack([x, y]), k=1)
        margin = nearest - self._reach - self._r_max
        near = margin <= self.safe + slack
        if near.any():
            margin[near] = self.index.margins(x[near], y[near], heading_deg[near], self.footprint)[0]
        return margin

    def states(self, x, y, heading_deg, slack: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Margin and "pose within limits" at each (x, y, heading), arrays broadcast together.

        Margins are exact up to ``safe_distance + slack``, lower bounds beyond (see :meth:`margins`).
        """
        x, y, h = (np.ascontiguousarray(a, dtype=np.float64) for a in np.broadcast_arrays(x, y, heading_deg))
        margin = self.margins(x.ravel(), y.ravel(), h.ravel(), slack)
        return margin.reshape(x.shape), self.pose_ok(x.ravel(), y.ravel(), h.ravel()).reshape(x.shape)

    def pose_ok(self, x, y, heading_deg) -> np.ndarray:
        """Pose within limits (no flag) at each of the flat arrays' poses, solved TICK_POSES at a time
        with a tick after each batch when the checker has a ``tick``."""
        if self.tick is None:
            return solve_poses(self.terrain, self.geometry, x, y, heading_deg, mode=self.mode).flags == 0
        ok = np.empty(x.size, dtype=bool)
        for a in range(0, x.size, TICK_POSES):
            part = slice(a, a + TICK_POSES)
            ok[part] = solve_poses(self.terrain, self.geometry, x[part], y[part], heading_deg[part],
                                   mode=self.mode).flags == 0
            self.tick(ok[part].size)
        return ok

    def legs(self, p, q, turn_from=None) -> LegReport:
        """Check the straight legs ``p[k] → q[k]`` and the turn at each ``p[k]`` from ``turn_from[k]``.

        ``turn_from`` is the heading the rover arrives with at ``p[k]``; NaN (or None for all)
        means the drive starts there, with no turn.
        """
        p, q = np.asarray(p, dtype=np.float64).reshape(-1, 2), np.asarray(q, dtype=np.float64).reshape(-1, 2)
        k = len(p)
        turn_from = np.full(k, np.nan) if turn_from is None else np.asarray(turn_from, dtype=np.float64)
        delta = q - p
        length = np.hypot(delta[:, 0], delta[:, 1])
        counts = np.maximum(np.ceil(length / self.step - 1e-9), 1).astype(np.int64)
        heading = compass_heading(delta[:, 0], delta[:, 1])
        ok = np.ones(k, dtype=bool)
        turn_bad = self._turns(p, turn_from, heading)
        ok &= ~turn_bad
        bad = []
        # Batches of whole legs, each within the sample budget (a lone long leg is its own batch).
        ends = np.cumsum(counts + 1)
        a = 0
        while a < k:
            b = max(int(np.searchsorted(ends, (ends[a - 1] if a else 0) + CHUNK_SAMPLES, side="right")), a + 1)
            bad.append(self._straight(p[a:b], q[a:b], delta[a:b], counts[a:b], heading[a:b], ok[a:b], a))
            a = b
        bad_leg = np.concatenate([x[0] for x in bad]) if bad else np.zeros(0, np.int64)
        return LegReport(ok, turn_bad, bad_leg, np.concatenate([x[1] for x in bad]) if bad else np.zeros(0),
                         np.concatenate([x[2] for x in bad]) if bad else np.zeros(0))

    def _straight(self, p, q, delta, counts, heading, ok, offset):
        """Sample legs like ``sample_path``; margins first, poses only for legs still in question."""
        owner = np.repeat(np.arange(len(p)), counts + 1)
        start = np.concatenate([[0], np.cumsum(counts + 1)[:-1]])
        frac = (np.arange(owner.size) - start[owner]) / counts[owner]
        x = p[owner, 0] + frac * delta[owner, 0]
        y = p[owner, 1] + frac * delta[owner, 1]
        last = start + counts  # the leg's end is its end point exactly, as in sample_path
        x[last], y[last] = q[:, 0], q[:, 1]
        h = heading[owner]
        good = self.margins(x, y, h) > self.safe
        np.logical_and.at(ok, owner, good)
        todo = ok[owner]
        if todo.any():
            good[todo] = self.pose_ok(x[todo], y[todo], h[todo])
            np.logical_and.at(ok, owner[todo], good[todo])
        return owner[~good] + offset, x[~good], y[~good]

    def _turns(self, p, turn_from, heading) -> np.ndarray:
        """True where the sweep from ``turn_from`` to the leg's heading is unsafe or out of limits."""
        angle = np.where(np.isfinite(turn_from), turn_angles(np.nan_to_num(turn_from), heading), 0.0)
        turning = np.flatnonzero(np.abs(angle) > 1e-9)
        bad = np.zeros(len(p), dtype=bool)
        if turning.size == 0:
            return bad
        steps = np.maximum(np.ceil(np.abs(angle[turning]) / MAX_STEP_DEG), 1).astype(np.int64)
        owner = np.repeat(np.arange(turning.size), steps + 1)
        start = np.concatenate([[0], np.cumsum(steps + 1)[:-1]])
        frac = (np.arange(owner.size) - start[owner]) / steps[owner]
        h = (turn_from[turning][owner] + frac * angle[turning][owner]) % 360.0
        x, y = p[turning, 0][owner], p[turning, 1][owner]
        margin = self.margins(x, y, h, self.turn_error)
        good = (margin - self.turn_error > self.safe) & self.pose_ok(x, y, h)
        sweep_ok = np.ones(turning.size, dtype=bool)
        np.logical_and.at(sweep_ok, owner, good)
        bad[turning] = ~sweep_ok
        return bad
