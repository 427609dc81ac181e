"""Compiled per-pose pieces shared by the two pose solvers.

Both solvers share one contact model: each axle sits ``radius`` straight
above the terrain under it. ``small_angle`` places the wheels horizontally
by the heading alone and walks the linkage per side (docs/design.md §5); ``exact``
solves the six contact equations for (z, pitch, roll, rocker, bogie L,
bogie R) by Newton's method, starting from the small-angle pose.

The rover comes in as the tuple ``G`` of :func:`wits.rover.linkage.pack`
and per-pose values travel as scalars and tuples: arrays handed to inlined
helpers cost reference-count updates on every pose. Angles inside are
radians; outputs are degrees.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..terrain.sampling import nearest
from .linkage import G_WX0, G_WX1, G_WX2, G_WZ, G_BX, G_BZ, G_RLEN, G_C0, G_S0, G_CARRIES
from .flags import BOGIE, CLEARANCE, ROCKER, TILT, WHEEL_STEP

NAN = np.nan
DEG = 180.0 / math.pi
JIT = dict(cache=True, nogil=True, error_model="numpy")


@nb.njit(inline="always", **JIT)
def side_chain(h_front, h_mid, h_rear, G, angles):
    """Small-angle chain of one side from its three axle heights.

    Returns (ok, rocker link change, bogie link angle, rocker pivot height,
    sin and cos of the rocker link change); the two angles only when
    ``angles`` (heights alone need no trigonometry: sines and cosines come
    from the link vectors themselves).
    """
    bx, bz, wz, r_len, c0, s0 = G[G_BX], G[G_BZ], G[G_WZ], G[G_RLEN], G[G_C0], G[G_S0]
    if G[G_CARRIES] == 0.0:   # middle_rear: bogie middle+rear, rocker's own wheel in front
        xa, xb, xw, ha, hb, hw = G[G_WX1], G[G_WX2], G[G_WX0], h_mid, h_rear, h_front
    else:              # front_middle: bogie front+middle, rocker's own wheel behind
        xa, xb, xw, ha, hb, hw = G[G_WX0], G[G_WX1], G[G_WX2], h_front, h_mid, h_rear
    dx = xa - xb
    dz = ha - hb
    if abs(dz) >= dx:  # the bogie link would have to stretch to reach both wheels
        return False, NAN, NAN, NAN, NAN, NAN
    inv = 1.0 / math.sqrt(dx * dx + dz * dz)
    zb = ha + (bx - xa) * dz * inv + (bz - wz) * dx * inv
    if G[G_CARRIES] == 0.0:
        xf, zf, zf_nom, za = xw, hw, wz, zb
    else:
        xf, zf, zf_nom, za = bx, zb, bz, hw
    ez = zf - za
    if abs(ez) >= r_len:
        return False, NAN, NAN, NAN, NAN, NAN
    # The rocker link is rigid and, unlike the bogie's, not level in the
    # nominal pose: its rise between the two end heights fixes its angle
    # (sin = rise / length); atan2 over the nominal horizontal run would
    # shrink every rotation by cos² of the nominal angle.
    sp = ez / r_len
    cp = math.sqrt(1.0 - sp * sp)
    sd = sp * c0 - cp * s0  # sin, cos of the link's rotation from nominal
    cd = cp * c0 + sp * s0
    zr = zf - xf * sd - zf_nom * cd
    if angles:
        return True, math.atan2(sd, cd), math.atan2(dz, dx), zr, sd, cd
    return True, 0.0, 0.0, zr, sd, cd


@nb.njit(inline="always", **JIT)
def rotation_sc(sh, ch, sp, cp, sr, cr):
    """World-from-body rotation from sines and cosines of heading, pitch and roll."""
    # R = Rz(90° - heading) · Ry(-pitch) · Rx(roll)
    m00, m01, m02 = cp, -sp * sr, -sp * cr
    m10, m11, m12 = 0.0, cr, -sr
    return (sh * m00 - ch * m10, sh * m01 - ch * m11, sh * m02 - ch * m12,
            ch * m00 + sh * m10, ch * m01 + sh * m11, ch * m02 + sh * m12,
            sp, cp * sr, cp * cr)


@nb.njit(inline="always", **JIT)
def rotation(sh, ch, pitch, roll):
    """World-from-body rotation for compass heading (sin, cos), pitch and roll."""
    return rotation_sc(sh, ch, math.sin(pitch), math.cos(pitch), math.sin(roll), math.cos(roll))


@nb.njit(inline="always", **JIT)
def clearance_and_step(zmax, relief, x0, y0, dx, dy, px, py, sh, ch, zc, R, small, bxs, bys, bz, cx, cy):
    """Belly clearance, the largest wheel step and the tilt of one pose (rotation ``R``).

    Clearance: lowest belly-pan sample minus the highest terrain around it
    (``zmax``, the terrain's local maximum over one sample spacing, so no
    rock between samples is missed; samples off the terrain are skipped).
    Wheel step: the largest height difference between the terrain under an
    axle (tuples ``cx, cy``) and any point within one wheel radius
    (``relief``, the terrain's local relief over a wheel diameter): the edge
    a wheel is on or about to meet, whatever the direction.
    """
    # The body z axis (third column of R) against the vertical; atan2 of its
    # horizontal and vertical parts stays precise at small tilts.
    tilt = math.atan2(math.sqrt(R[2] * R[2] + R[5] * R[5]), R[8])
    clear = math.inf
    for m in range(bxs.size):
        b0, b1 = bxs[m], bys[m]
        if small:  # horizontal placement by heading only, as in the seed
            qx = px + b0 * sh - b1 * ch
            qy = py + b0 * ch + b1 * sh
        else:
            qx = px + R[0] * b0 + R[1] * b1 + R[2] * bz
            qy = py + R[3] * b0 + R[4] * b1 + R[5] * bz
        qz = zc + R[6] * b0 + R[7] * b1 + R[8] * bz
        g = nearest(zmax, x0, y0, dx, dy, qx, qy)
        if qz - g < clear:  # NaN (off terrain) compares False and is skipped
            clear = qz - g
    if clear == math.inf:
        clear = NAN
    step = 0.0
    for w in range(6):
        d = nearest(relief, x0, y0, dx, dy, cx[w], cy[w])
        if d > step:
            step = d
    return clear, step, tilt


@nb.njit(inline="always", **JIT)
def limit_flags(tilt, rocker, bl, br, clear, step, limits):
    f = 0
    if tilt > limits[0]:
        f |= TILT
    if abs(rocker) > limits[1]:
        f |= ROCKER
    if abs(bl) > limits[2] or abs(br) > limits[2]:
        f |= BOGIE
    if clear < limits[3]:
        f |= CLEARANCE
    if step > limits[4]:
        f |= WHEEL_STEP
    return f


@nb.njit(inline="always", **JIT)
def store(k, out, zc, pitch, roll, tilt, rocker, bl, br, clear, step):
    """Write one pose into the (9, n) output block (angles to degrees)."""
    out[0, k] = zc
    out[1, k] = pitch * DEG
    out[2, k] = roll * DEG
    out[3, k] = tilt * DEG
    out[4, k] = rocker * DEG
    out[5, k] = bl * DEG
    out[6, k] = br * DEG
    out[7, k] = clear
    out[8, k] = step
