"""Path sampling (docs/design.md §6): the polyline through the waypoints, in equal steps per leg."""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import InputError
from ..validation import coordinates, positive_float

MAX_SAMPLES = 20_000_000  # beyond this a typo in `step` would exhaust memory, not plan a drive


class PathSamples(NamedTuple):
    s: np.ndarray            # distance along the path from the first waypoint [m]
    x: np.ndarray
    y: np.ndarray
    heading_deg: np.ndarray  # compass heading of the sample's leg
    leg: np.ndarray          # index of the leg a sample starts (last sample: last leg)
    waypoint_s: np.ndarray   # distance of each (kept) waypoint along the path


def as_waypoints(waypoints) -> np.ndarray:
    """Waypoints as an (n, 2) float array with consecutive duplicates dropped.

    A repeated click on the same spot is not a leg, so it is dropped rather
    than given an undefined heading.
    """
    pts = coordinates(waypoints, "waypoints")
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise InputError(f"must be a list of (x, y) pairs, got shape {pts.shape}", field="waypoints")
    if len(pts) < 2:
        raise InputError(f"need at least two waypoints, got {len(pts)}", field="waypoints")
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.hypot(*np.diff(pts, axis=0).T) > 1e-9
    pts = pts[keep]
    if len(pts) < 2:
        raise InputError("need at least two distinct waypoints", field="waypoints")
    return pts


def compass_heading(dx, dy) -> np.ndarray:
    """Degrees clockwise from north in [0, 360).

    Examples
    --------
    >>> compass_heading(np.array([1.0, 0.0, -5.6e-17]), np.array([0.0, -1.0, 10.0])).tolist()
    [90.0, 180.0, 0.0]
    """
    h = np.degrees(np.arctan2(dx, dy)) % 360.0
    # A tiny negative angle rounds to 360.0 after the modulo; that is north.
    return np.where(h >= 360.0, 0.0, h)


def sample_path(waypoints, step: float) -> PathSamples:
    """Sample the polyline: each leg of length L in ``ceil(L / step)`` equal intervals.

    Both ends are included and shared waypoints appear once.

    Examples
    --------
    >>> p = sample_path([(0, 0), (0, 1), (1, 1)], step=0.4)
    >>> p.s.round(3).tolist()
    [0.0, 0.333, 0.667, 1.0, 1.333, 1.667, 2.0]
    >>> p.heading_deg.tolist()
    [0.0, 0.0, 0.0, 90.0, 90.0, 90.0, 90.0]
    """
    pts = as_waypoints(waypoints)
    step = positive_float(step, "step")
    delta = np.diff(pts, axis=0)
    length = np.hypot(delta[:, 0], delta[:, 1])
    with np.errstate(over="ignore"):
        intervals = np.maximum(np.ceil(length / step - 1e-9), 1)
    total = float(intervals.sum()) + 1  # in floats first: a tiny step must not overflow int64
    if not total <= MAX_SAMPLES:
        raise InputError(f"step {step:g} m would make {total:.3g} samples (at most {MAX_SAMPLES})", field="step")
    counts = intervals.astype(np.int64)
    total = int(total)
    leg = np.repeat(np.arange(len(counts)), counts)
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    frac = (np.arange(total - 1) - start[leg]) / counts[leg]
    xy = pts[leg] + frac[:, None] * delta[leg]
    xy = np.vstack([xy, pts[-1]])
    waypoint_s = np.concatenate([[0.0], np.cumsum(length)])
    s = np.append(waypoint_s[leg] + frac * length[leg], waypoint_s[-1])
    leg = np.append(leg, len(counts) - 1)
    heading = compass_heading(delta[:, 0], delta[:, 1])
    return PathSamples(s, xy[:, 0].copy(), xy[:, 1].copy(), heading[leg], leg, waypoint_s)
