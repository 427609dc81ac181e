"""The seed's small-angle pose solver (docs/design.md §5), compiled."""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..terrain.sampling import bilinear
from .flags import OFF_TERRAIN, UNREACHABLE
from .linkage import G_WX0, G_WX1, G_WX2, G_WY0, G_WY1, G_WY2, G_RADIUS, G_YEFF, G_W0, G_W1, G_W2
from .kernels import JIT, clearance_and_step, limit_flags, rotation_sc, side_chain, store

NAN = np.nan
NO_POSE = (NAN,) * 10


@nb.njit(inline="always", **JIT)
def wheel(z, x0, y0, dx, dy, px, py, sh, ch, wx, wy, radius):
    """Contact point (heading-only placement) and axle height of one wheel."""
    qx = px + wx * sh - wy * ch
    qy = py + wx * ch + wy * sh
    return qx, qy, bilinear(z, x0, y0, dx, dy, qx, qy) + radius


@nb.njit(inline="always", **JIT)
def small_pose(z, x0, y0, dx, dy, px, py, sh, ch, G):
    """One small-angle pose.

    Returns (flag, (zc, pitch, roll, rocker, bogie_l, bogie_r, sin pitch,
    cos pitch, sin roll, cos roll), axle heights, contact x, contact y), the
    last three as 6-tuples in docs/design.md's wheel order (§4). Sines and cosines come by
    algebra from the link vectors, which saves four transcendental calls.
    """
    r = G[G_RADIUS]
    x0a, y0a, h0 = wheel(z, x0, y0, dx, dy, px, py, sh, ch, G[G_WX0], G[G_WY0], r)
    x1a, y1a, h1 = wheel(z, x0, y0, dx, dy, px, py, sh, ch, G[G_WX1], G[G_WY1], r)
    x2a, y2a, h2 = wheel(z, x0, y0, dx, dy, px, py, sh, ch, G[G_WX2], G[G_WY2], r)
    x3a, y3a, h3 = wheel(z, x0, y0, dx, dy, px, py, sh, ch, G[G_WX0], -G[G_WY0], r)
    x4a, y4a, h4 = wheel(z, x0, y0, dx, dy, px, py, sh, ch, G[G_WX1], -G[G_WY1], r)
    x5a, y5a, h5 = wheel(z, x0, y0, dx, dy, px, py, sh, ch, G[G_WX2], -G[G_WY2], r)
    heights = (h0, h1, h2, h3, h4, h5)
    cx = (x0a, x1a, x2a, x3a, x4a, x5a)
    cy = (y0a, y1a, y2a, y3a, y4a, y5a)
    if not (h0 == h0 and h1 == h1 and h2 == h2 and h3 == h3 and h4 == h4 and h5 == h5):
        return OFF_TERRAIN, NO_POSE, heights, cx, cy
    lever = 2.0 * G[G_YEFF]
    # Roll first, from the linearised chains (each rocker pivot height is a
    # fixed weighted mean of its side's axle heights), then remove from every
    # wheel the height the roll explains: corner and middle wheels run on
    # different tracks, and on a cross slope that difference would otherwise
    # show up as false bogie and rocker angles.
    d = G[G_W0] * (h0 - h3) + G[G_W1] * (h1 - h4) + G[G_W2] * (h2 - h5)
    inv = 1.0 / math.sqrt(d * d + lever * lever)
    lift, c1 = d * inv, lever * inv  # sin and cos of that roll
    ok_l, dphi_l, th_l, zr_l, sl, cl = side_chain(h0 - G[G_WY0] * lift, h1 - G[G_WY1] * lift, h2 - G[G_WY2] * lift, G, True)
    ok_r, dphi_r, th_r, zr_r, sr_, cr_ = side_chain(h3 + G[G_WY0] * lift, h4 + G[G_WY1] * lift, h5 + G[G_WY2] * lift, G, True)
    if not (ok_l and ok_r):
        return UNREACHABLE, NO_POSE, heights, cx, cy
    d2 = zr_l - zr_r
    inv = 1.0 / math.sqrt(d2 * d2 + lever * lever)
    s2, c2 = d2 * inv, lever * inv
    sr, cr = lift * c2 + c1 * s2, c1 * c2 - lift * s2  # roll = first estimate + residual
    # pitch is half the sum of the two link changes: half-angle formulas.
    c_sum = cl * cr_ - sl * sr_
    s_sum = sl * cr_ + cl * sr_
    cp = math.sqrt(max(0.0, 0.5 * (1.0 + c_sum)))
    sp = s_sum / (2.0 * cp) if cp > 0.0 else 1.0
    pose = (0.5 * (zr_l + zr_r), 0.5 * (dphi_l + dphi_r), math.atan2(sr, cr), 0.5 * (dphi_l - dphi_r),
            th_l - dphi_l, th_r - dphi_r, sp, cp, sr, cr)
    return 0, pose, heights, cx, cy


@nb.njit(**JIT)
def solve_small_angle(z, zmax, relief, x0, y0, dx, dy, xs, ys, heading, G, bxs, bys, bzb, limits,
                      out, wheel_z, flags):
    """Small-angle poses for every (xs, ys, heading [rad]) into ``out`` (9, n)."""
    last = NAN
    sh = ch = 0.0
    for k in range(xs.size):
        px, py = xs[k], ys[k]
        if heading[k] != last:  # along a path the heading is constant per leg
            last = heading[k]
            sh, ch = math.sin(last), math.cos(last)
        flag, pose, heights, cx, cy = small_pose(z, x0, y0, dx, dy, px, py, sh, ch, G)
        if flag != 0:  # no pose: every column NaN, the wheels' too
            flags[k] = flag
            out[:, k] = NAN
            wheel_z[k, :] = NAN
            continue
        for w in range(6):
            wheel_z[k, w] = heights[w]
        zc, pitch, roll, rocker, bl, br, sp, cp, sr, cr = pose
        R = rotation_sc(sh, ch, sp, cp, sr, cr)
        clear, step, tilt = clearance_and_step(zmax, relief, x0, y0, dx, dy, px, py, sh, ch, zc, R, True,
                                               bxs, bys, bzb, cx, cy)
        flags[k] = limit_flags(tilt, rocker, bl, br, clear, step, limits)
        store(k, out, zc, pitch, roll, tilt, rocker, bl, br, clear, step)
