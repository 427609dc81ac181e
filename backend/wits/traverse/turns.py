"""Turns in place at the waypoints: a rocker-bogie rover stops and pivots about its centre from the
heading of one leg to the next. The footprint sweeps a fan that a straight path never covers, so
the sweep is checked against the hazards and the rover's limits like any other sample, and
reported as its own spans (of zero length along the path, at the waypoint's distance).
"""
from __future__ import annotations

import math

import numpy as np

from ..rover.flags import NO_POSE, VIOLATIONS, PoseFlag
from ..rover.poses import solve_poses
from .hazards import HazardIndex

MAX_STEP_DEG = 2.0  # heading increment while sweeping


def turn_angles(heading_from, heading_to) -> np.ndarray:
    """Signed shortest turn in degrees, in (-180, 180]; > 0 clockwise (compass sense).

    Examples
    --------
    >>> turn_angles(np.array([350.0, 90.0, 0.0]), np.array([10.0, 0.0, 180.0])).tolist()
    [20.0, -90.0, 180.0]
    """
    d = (np.asarray(heading_to, float) - np.asarray(heading_from, float)) % 360.0
    return np.where(d > 180.0, d - 360.0, d)


def sweep_error(footprint, step_deg: float) -> float:
    """How far the true swept fan can reach beyond the union of the sampled rectangles [m].

    Between two sampled headings a footprint corner at distance R travels on an arc whose chord
    lies inside the sampled rectangles' union; the arc bulges at most R (1 − cos(Δ/2)) past it.

    Examples
    --------
    >>> round(sweep_error((-1.5, 1.6, 1.4), 2.0), 6)
    0.000324
    """
    fx0, fx1, fy = footprint
    reach = math.hypot(max(abs(fx0), abs(fx1)), fy)
    return reach * (1.0 - math.cos(math.radians(step_deg) / 2.0))


def check_turns(terrain, geometry, path, index: HazardIndex, classify, mode: str,
                start_heading_deg: float | None = None) -> list[dict]:
    """One record per interior waypoint where the heading changes, and one at the first waypoint when
    the rover starts facing elsewhere (``start_heading_deg`` given and not the first leg's heading).

    ``path`` is a :class:`~wits.traverse.path.PathSamples`; ``classify`` maps margins to classes.
    Each record: ``waypoint`` (index among the kept waypoints), ``s``, ``x``, ``y``,
    ``from_heading_deg``, ``to_heading_deg``, ``angle_deg`` (signed, > 0 clockwise), ``margin_m``
    (smallest over the sweep, made conservative by :func:`sweep_error`), ``class``,
    ``nearest_hazard`` and ``flags`` (pose flags raised at any heading of the sweep).
    """
    legs = path.leg
    ends = np.flatnonzero(np.diff(legs) != 0) + 1  # first sample of each new leg = the waypoint
    h_from = path.heading_deg[ends - 1]
    if start_heading_deg is not None:  # the first waypoint (sample 0) turns from the start heading
        ends = np.concatenate([[0], ends])
        h_from = np.concatenate([[float(start_heading_deg) % 360.0], h_from])
    if ends.size == 0:
        return []
    h_to = path.heading_deg[ends]
    angle = turn_angles(h_from, h_to)
    turning = np.abs(angle) > 1e-9
    ends, h_from, angle = ends[turning], h_from[turning], angle[turning]
    if ends.size == 0:
        return []
    steps = np.maximum(np.ceil(np.abs(angle) / MAX_STEP_DEG), 1).astype(np.int64)
    owner = np.repeat(np.arange(ends.size), steps + 1)
    start = np.concatenate([[0], np.cumsum(steps + 1)[:-1]])
    frac = (np.arange(owner.size) - start[owner]) / steps[owner]
    headings = (h_from[owner] + frac * angle[owner]) % 360.0
    x, y = path.x[ends][owner], path.y[ends][owner]
    footprint = geometry.footprint()
    margin, nearest = index.margins(x, y, headings, footprint)
    margin = margin - sweep_error(footprint, float(np.max(np.abs(angle) / steps)))
    poses = solve_poses(terrain, geometry, x, y, headings, mode=mode)
    records = []
    for k in range(ends.size):
        sel = owner == k
        m = margin[sel]
        worst = int(np.argmin(m))
        flags = int(np.bitwise_or.reduce(poses.flags[sel]))
        records.append({
            "waypoint": int(legs[ends[k]]), "s": float(path.s[ends[k]]), "x": float(path.x[ends[k]]),
            "y": float(path.y[ends[k]]), "from_heading_deg": float(h_from[k]),
            "to_heading_deg": float(path.heading_deg[ends[k]]), "angle_deg": float(angle[k]),
            "margin_m": float(m[worst]), "class": str(classify(m[worst:worst + 1])[0]),
            "nearest_hazard": int(nearest[sel][worst]),
            "flags": [f.name.lower() for f in PoseFlag if flags & f and f & (VIOLATIONS | NO_POSE)],
        })
    return records
