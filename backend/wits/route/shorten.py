"""Shorten a verified polyline to few waypoints: greedy line of sight, then pull corners in.

From the current vertex the farthest later vertex is taken whose straight leg (with the turn in
place onto it) passes the :class:`~wits.route.legs.LegChecker`, and from which the drive can go
on: the next leg of the input, with the turn onto it from the new heading, passes too. That
look-ahead keeps the walk from ever being stuck, because the input's own next leg is always a
way on: the input polyline is verified leg by leg, turns included. The corners left are then
pulled toward the line between their neighbours as far as the checks allow (the grid's corners
stand off obstacles by up to a cell more than they need).
"""
from __future__ import annotations

import numpy as np

from ..traverse.path import compass_heading

BATCH = 12  # candidates checked together, farthest first
PULL_STEPS = 8  # fractions of the way to the neighbours' line tried for each corner


def shorten(checker, vertices, keep=None, arrive_heading: float = np.nan) -> list[int]:
    """Indices of the vertices the shortened path keeps (always the first and the last).

    Parameters
    ----------
    checker : LegChecker
    vertices : (n, 2) array
        A polyline whose every leg, with the turn onto it, passes ``checker``.
    keep : (n,) bool array, optional
        Vertices that must stay (the plan's waypoints when they are kept); no leg skips one.
    arrive_heading : float
        Heading at the first vertex before the drive (NaN: the drive starts there).

    Examples
    --------
    >>> import numpy as np, wits
    >>> from wits.route.legs import LegChecker
    >>> flat = wits.Terrain.from_array(np.zeros((200, 200)), cell_size=0.1)
    >>> check = LegChecker(flat, wits.rovers.get("m2020"), [wits.Hazard(x=10, y=10, radius=1)], 0.1, 1.0,
    ...                    "small_angle")
    >>> detour = np.array([[3.0, 10], [3, 4], [10, 4], [17, 4], [17, 10]])
    >>> shorten(check, detour)
    [0, 2, 4]
    """
    v = np.asarray(vertices, dtype=np.float64)
    n = len(v)
    keep = np.zeros(n, dtype=bool) if keep is None else np.asarray(keep, dtype=bool)
    out, i, heading_in = [0], 0, arrive_heading
    while i < n - 1:
        stop = next((k for k in range(i + 1, n) if keep[k]), n - 1)
        j = _farthest(checker, v, i, stop, heading_in)
        heading_in = float(compass_heading(*(v[j] - v[i])))
        out.append(j)
        i = j
    return out


def _farthest(checker, v, i: int, stop: int, heading_in: float) -> int:
    """The farthest vertex in ``(i + 1, stop]`` reachable from ``i`` that leaves a way on."""
    candidates = np.arange(stop, i + 1, -1)  # i + 1 itself needs no check: the input's own leg
    last = len(v) - 1
    for a in range(0, candidates.size, BATCH):
        js = candidates[a:a + BATCH]
        d = v[js] - v[i]
        heading = compass_heading(d[:, 0], d[:, 1])
        first = checker.legs(np.repeat(v[i:i + 1], js.size, axis=0), v[js], np.full(js.size, heading_in))
        ok = first.ok.copy()
        go_on = ok & (js < last)
        if go_on.any():
            nxt = js[go_on]
            onward = checker.legs(v[nxt], v[nxt + 1], heading[go_on])
            ok[np.flatnonzero(go_on)] = onward.ok
        if ok.any():
            return int(js[np.argmax(ok)])
    return i + 1


def tighten(checker, vertices, keep=None, arrive_heading: float = np.nan, rounds: int = 2) -> np.ndarray:
    """Move each free corner toward the straight line between its neighbours, keeping every check.

    ``vertices`` must pass ``checker`` leg by leg with its turns; so does the result, which is
    never longer.

    Examples
    --------
    >>> import numpy as np, wits
    >>> from wits.route.legs import LegChecker
    >>> flat = wits.Terrain.from_array(np.zeros((200, 200)), cell_size=0.1)
    >>> check = LegChecker(flat, wits.rovers.get("m2020"), [wits.Hazard(x=10, y=10, radius=1)], 0.1, 1.0,
    ...                    "small_angle")
    >>> wide = np.array([[3.0, 10], [10, 3], [17, 10]])  # the corner 7 m below the boulder; 3.9 m would do
    >>> bool(5.0 < tighten(check, wide)[1, 1] < 6.2)
    True
    """
    v = np.array(vertices, dtype=np.float64)
    n = len(v)
    keep = np.zeros(n, dtype=bool) if keep is None else np.asarray(keep, dtype=bool)
    lam = np.arange(PULL_STEPS, 0, -1) / PULL_STEPS
    for _ in range(rounds):
        for k in range(1, n - 1):
            if keep[k]:
                continue
            a, c = v[k - 1], v[k + 1]
            ac = c - a
            t = a + np.clip(np.dot(v[k] - a, ac) / max(np.dot(ac, ac), 1e-18), 0.0, 1.0) * ac
            cand = v[k] + lam[:, None] * (t - v[k])
            ok = _fits(checker, v, k, cand, arrive_heading)
            if ok.any():
                v[k] = cand[np.argmax(ok)]
    return v


def _fits(checker, v, k: int, cand, arrive_heading: float) -> np.ndarray:
    """Per candidate position of corner ``k``: its two legs and the turns at both ends and beyond pass."""
    m = len(cand)
    a, c = v[k - 1], v[k + 1]
    into_a = arrive_heading if k == 1 else float(compass_heading(*(a - v[k - 2])))
    d1, d2 = cand - a, c - cand
    h1, h2 = compass_heading(d1[:, 0], d1[:, 1]), compass_heading(d2[:, 0], d2[:, 1])
    p = [np.repeat([a], m, 0), cand]
    q = [cand, np.repeat([c], m, 0)]
    turn = [np.full(m, into_a), h1]
    if k + 2 < len(v):  # the turn at c onto the next leg changes with the heading into c
        p.append(np.repeat([c], m, 0))
        q.append(np.repeat([v[k + 2]], m, 0))
        turn.append(h2)
    report = checker.legs(np.concatenate(p), np.concatenate(q), np.concatenate(turn))
    return report.ok.reshape(len(p), m).all(axis=0)
