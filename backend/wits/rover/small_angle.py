"""The seed's small-angle pose solver (docs/design.md §5), compiled."""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..terrain.sampling import bilinear
from .flags import CLEARANCE, OFF_TERRAIN, UNREACHABLE
from .linkage import G_WX0, G_WX1, G_WX2, G_WY0, G_WY1, G_WY2, G_RADIUS, G_YEFF, G_W0, G_W1, G_W2
from .kernels import JIT, limit_flags, rotation_sc, side_chain, store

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
    flag, pose = chain(h0, h1, h2, h3, h4, h5, G)
    return flag, pose, heights, cx, cy


@nb.njit(inline="always", **JIT)
def chain(h0, h1, h2, h3, h4, h5, G):
    """Steps 3-5 of docs/design.md §5.2 from the six axle heights: (flag, pose) as in :func:`small_pose`."""
    if not (h0 == h0 and h1 == h1 and h2 == h2 and h3 == h3 and h4 == h4 and h5 == h5):
        return OFF_TERRAIN, NO_POSE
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
        return UNREACHABLE, NO_POSE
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
    return 0, pose


@nb.njit(inline="always", **JIT)
def cell(z, ncols, nrows, x0, y0, rdx, rdy, x, y):
    """``sampling.nearest`` on the flattened grid ``z``: NaN outside the raster.

    ``rdx, rdy`` are ``1 / dx, 1 / dy`` (the same bits as the inline
    reciprocal there); the unsigned flat index needs no negative-index
    fix-up per read.
    """
    fj = (x - x0) * rdx
    fi = (y0 - y) * rdy
    if fj >= 0.0 and fi >= 0.0 and fj < ncols and fi < nrows:
        return z[np.uint64(int(fi) * ncols + int(fj))]
    return NAN


@nb.njit(inline="always", **JIT)
def cell_in(z, ncols, x0, y0, rdx, rdy, x, y):
    """:func:`cell` for a point known to lie at least a cell inside the raster."""
    return z[np.uint64(int((y0 - y) * rdy) * ncols + int((x - x0) * rdx))]


@nb.njit(**JIT)
def solve_small_angle(z, zmax, relief, x0, y0, dx, dy, xs, ys, heading, G, bxs, bys, bzb, limits,
                      out, wheel_z, flags):
    """Small-angle poses for every (xs, ys, heading [rad]) into ``out`` (9, n).

    Bit for bit the seed's chain (docs/design.md §5.2); what is arranged for
    speed: the heading's sine and cosine are reused along a leg; a pose whose
    wheels and belly samples all lie a cell or more inside the raster (the
    disc of radius ``reach`` around it, checked once) reads the clearance and
    step grids without a bounds check per sample; every column but the
    clearance is stored before the belly loop, so little stays live across
    it; and the belly minimum runs as two independent chains (a minimum does
    not depend on the order of its terms).
    """
    nrows, ncols = z.shape
    zm, rl = zmax.reshape(zmax.size), relief.reshape(relief.size)
    rdx, rdy = 1.0 / dx, 1.0 / dy
    nbel = bxs.size
    reach = 0.0  # farthest wheel contact or belly sample from the body origin
    for m in range(nbel):
        reach = max(reach, math.sqrt(bxs[m] * bxs[m] + bys[m] * bys[m]))
    for w in (G_WX0, G_WX1, G_WX2):
        for v in (G_WY0, G_WY1, G_WY2):
            reach = max(reach, math.sqrt(G[w] * G[w] + G[v] * G[v]))
    rx, ry = reach * rdx + 1.0, reach * rdy + 1.0  # in cells, with a cell to spare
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
            for i in range(9):
                out[i, k] = NAN
            for w in range(6):
                wheel_z[k, w] = NAN
            continue
        for w in range(6):
            wheel_z[k, w] = heights[w]
        zc, pitch, roll, rocker, bl, br, sp, cp, sr, cr = pose
        R = rotation_sc(sh, ch, sp, cp, sr, cr)
        tilt = math.atan2(math.sqrt(R[2] * R[2] + R[5] * R[5]), R[8])
        fj, fi = (px - x0) * rdx, (y0 - py) * rdy
        inside = fj >= rx and fi >= ry and fj <= ncols - rx and fi <= nrows - ry
        step = 0.0
        for w in range(6):
            d = cell_in(rl, ncols, x0, y0, rdx, rdy, cx[w], cy[w]) if inside else \
                cell(rl, ncols, nrows, x0, y0, rdx, rdy, cx[w], cy[w])
            if d > step:
                step = d
        f = limit_flags(tilt, rocker, bl, br, math.inf, step, limits)
        store(k, out, zc, pitch, roll, tilt, rocker, bl, br, NAN, step)
        r6, r7, r8 = R[6], R[7], R[8]
        clear = clear2 = math.inf
        if inside:
            for j in range(nbel >> 1):
                b0, b1, b2, b3 = bxs[2 * j], bys[2 * j], bxs[2 * j + 1], bys[2 * j + 1]
                q = zc + r6 * b0 + r7 * b1 + r8 * bzb - cell_in(zm, ncols, x0, y0, rdx, rdy, px + b0 * sh - b1 * ch,
                                                                 py + b0 * ch + b1 * sh)
                q2 = zc + r6 * b2 + r7 * b3 + r8 * bzb - cell_in(zm, ncols, x0, y0, rdx, rdy, px + b2 * sh - b3 * ch,
                                                                  py + b2 * ch + b3 * sh)
                clear = q if q < clear else clear
                clear2 = q2 if q2 < clear2 else clear2
            if nbel & 1:
                b0, b1 = bxs[nbel - 1], bys[nbel - 1]
                q = zc + r6 * b0 + r7 * b1 + r8 * bzb - cell_in(zm, ncols, x0, y0, rdx, rdy, px + b0 * sh - b1 * ch,
                                                                 py + b0 * ch + b1 * sh)
                clear = q if q < clear else clear
            clear = clear2 if clear2 < clear else clear
        else:
            for m in range(nbel):
                b0, b1 = bxs[m], bys[m]
                q = zc + r6 * b0 + r7 * b1 + r8 * bzb - cell(zm, ncols, nrows, x0, y0, rdx, rdy,
                                                             px + b0 * sh - b1 * ch, py + b0 * ch + b1 * sh)
                if q < clear:  # NaN (off terrain) compares False and is skipped
                    clear = q
        if clear == math.inf:
            clear = NAN
        elif clear < limits[3]:
            f |= CLEARANCE
        out[7, k] = clear
        flags[k] = f
