"""Where an executed track lies on a planned path: the distance along it and the signed offset from it."""
from __future__ import annotations

import numpy as np

from ..errors import InputError


def project_onto_path(path_x, path_y, x, y, neighbours: int = 8):
    """The along-track distance and cross-track offset of points relative to a polyline.

    Parameters
    ----------
    path_x, path_y : array_like, shape (m,)
        The planned path's vertices, in drive order (world metres, design.md §3.2); m ≥ 2.
    x, y : array_like, shape (n,)
        The points to place on it (an executed track).
    neighbours : int
        How many of the nearest vertices' segments are tried for each point: a path that passes near
        itself (a hairpin) is placed by the nearest of them, not merely the nearest vertex.

    Returns
    -------
    s : ndarray, shape (n,)
        Distance along the path of each point's foot (m), 0 at the first vertex.
    cross : ndarray, shape (n,)
        Signed offset from the path (m): > 0 left of the direction of travel (the body's +y, §3.5).
    tangent_heading_deg : ndarray, shape (n,)
        The compass heading (§3.4) of the segment each point falls on.

    Examples
    --------
    >>> s, c, h = project_onto_path([0, 0], [0, 10], [-1.0, 2.0], [4.0, 7.0])
    >>> s.tolist(), c.tolist(), h.tolist()
    ([4.0, 7.0], [1.0, -2.0], [0.0, 0.0])
    """
    from scipy.spatial import cKDTree  # here: a server imports this module at its start, and scipy's trees
    # (with scipy.sparse) cost it half a second it needs only once a drive is compared

    px, py = (np.asarray(v, dtype=float) for v in (path_x, path_y))
    x, y = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (x, y))
    if px.shape != py.shape or px.ndim != 1 or len(px) < 2:
        raise InputError("a planned path needs at least two points", field="planned")
    dx, dy = np.diff(px), np.diff(py)
    seg_len = np.hypot(dx, dy)
    keep = np.r_[True, seg_len > 1e-9]  # repeated vertices make no segment
    px, py = px[keep], py[keep]
    if len(px) < 2:
        raise InputError("a planned path needs two distinct points", field="planned")
    dx, dy = np.diff(px), np.diff(py)
    seg_len = np.hypot(dx, dy)
    s0 = np.r_[0.0, np.cumsum(seg_len)]
    k = min(neighbours, len(px))
    _, near = cKDTree(np.c_[px, py]).query(np.c_[x, y], k=k)
    near = near.reshape(len(x), k)
    # each vertex's two segments are candidates: the one ending there and the one starting there
    candidates = np.clip(np.concatenate([near - 1, near], axis=1), 0, len(seg_len) - 1)
    ax, ay = px[candidates], py[candidates]
    ux, uy = dx[candidates] / seg_len[candidates], dy[candidates] / seg_len[candidates]
    rx, ry = x[:, None] - ax, y[:, None] - ay
    along = np.clip(rx * ux + ry * uy, 0.0, seg_len[candidates])
    fx, fy = ax + along * ux, ay + along * uy
    best = np.argmin(np.hypot(x[:, None] - fx, y[:, None] - fy), axis=1)
    rows = np.arange(len(x))
    seg = candidates[rows, best]
    s = s0[seg] + along[rows, best]
    cross = (x - fx[rows, best]) * -uy[rows, best] + (y - fy[rows, best]) * ux[rows, best]
    heading = np.degrees(np.arctan2(dx[seg], dy[seg])) % 360.0
    return s, cross, heading


def wrap_deg(angle):
    """Angles folded into (−180, 180].

    Examples
    --------
    >>> wrap_deg(np.array([190.0, -180.0, 540.0, -10.0])).tolist()
    [-170.0, 180.0, 180.0, -10.0]
    """
    a = np.mod(np.asarray(angle, dtype=float), 360.0)
    return np.where(a > 180.0, a - 360.0, a)
