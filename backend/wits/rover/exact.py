"""Exact pose solver: the six contact equations without the small-tilt assumption.

Unknowns q = (z, pitch, roll, rocker, bogie_left, bogie_right) with the
differential coupling rocker_right = -rocker_left. Each equation says an
axle sits ``radius`` straight above the terrain at its true horizontal
position. Newton's method with the analytic terrain gradient; the small-angle
pose is the first guess, so it converges in a few steps.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..terrain.sampling import bilinear_grad
from .flags import OFF_TERRAIN, UNREACHABLE
from .linkage import G_BX, G_BZ, G_CARRIES, G_RADIUS, G_WX0, G_WY0, G_WZ
from .kernels import JIT, clearance_and_step, limit_flags, rotation, store
from .small_angle import small_pose

# The first guess called, not inlined: Newton's iterations take the time here, and inlining the whole
# small-angle pose again made this kernel's compile 13 s longer (a fresh install's first start).
first_guess = nb.njit(**JIT)(small_pose.py_func)

MAX_ITER = 40
TOL = 1e-9      # metres of contact error
EPS = 1e-7      # finite-difference step of the forward kinematics
HALF_PI = 0.5 * math.pi
NAN = np.nan


@nb.njit(inline="always", **JIT)
def forward(q, sh, ch, px, py, G, P):
    """World axle positions ``P`` (6, 3) of the pose ``q`` at (px, py, heading)."""
    R = rotation(sh, ch, q[1], q[2])
    bx, bz, wz = G[G_BX], G[G_BZ], G[G_WZ]
    own = 0 if G[G_CARRIES] == 0.0 else 2  # the wheel the rocker carries itself
    for s in range(2):
        sign = 1.0 - 2.0 * s
        d = q[3] * sign
        c1, s1 = math.cos(d), math.sin(d)
        c2, s2 = math.cos(d + q[4 + s]), math.sin(d + q[4 + s])
        bpx = bx * c1 - bz * s1
        bpz = bx * s1 + bz * c1
        for w in range(3):
            wx = G[G_WX0 + w]
            if w == own:
                ex = wx * c1 - wz * s1
                ez = wx * s1 + wz * c1
            else:
                ax, az = wx - bx, wz - bz
                ex = bpx + ax * c2 - az * s2
                ez = bpz + ax * s2 + az * c2
            ey = sign * G[G_WY0 + w]
            r = 3 * s + w
            P[r, 0] = px + R[0] * ex + R[1] * ey + R[2] * ez
            P[r, 1] = py + R[3] * ex + R[4] * ey + R[5] * ez
            P[r, 2] = q[0] + R[6] * ex + R[7] * ey + R[8] * ez


@nb.njit(inline="always", **JIT)
def _solve6(A, b, d):
    """Gaussian elimination with partial pivoting; False if singular."""
    n = 6
    for c in range(n):
        p = c
        for r in range(c + 1, n):
            if abs(A[r, c]) > abs(A[p, c]):
                p = r
        if abs(A[p, c]) < 1e-14:
            return False
        if p != c:
            for j in range(n):
                A[c, j], A[p, j] = A[p, j], A[c, j]
            b[c], b[p] = b[p], b[c]
        for r in range(c + 1, n):
            f = A[r, c] / A[c, c]
            for j in range(c, n):
                A[r, j] -= f * A[c, j]
            b[r] -= f * b[c]
    for c in range(n - 1, -1, -1):
        acc = b[c]
        for j in range(c + 1, n):
            acc -= A[c, j] * d[j]
        d[c] = acc / A[c, c]
    return True


@nb.njit(**JIT)
def newton(z, x0, y0, dx, dy, px, py, sh, ch, G, q, P, work):
    """Refine ``q`` in place; returns 0, OFF_TERRAIN or UNREACHABLE.

    ``work`` is a (16, 6) scratch block, allocated once per solve.
    """
    Pj = work[0:6, 0:3]
    A = work[6:12]
    qj, e, gx, gy, d = work[12], work[13], work[14], work[15], work[0:6, 3]
    for _ in range(MAX_ITER):
        forward(q, sh, ch, px, py, G, P)
        worst = 0.0
        for w in range(6):
            h, g0, g1 = bilinear_grad(z, x0, y0, dx, dy, P[w, 0], P[w, 1])
            if h != h:
                return OFF_TERRAIN
            e[w] = P[w, 2] - h - G[G_RADIUS]
            gx[w], gy[w] = g0, g1
            worst = max(worst, abs(e[w]))
        if worst < TOL:
            if abs(q[1]) < HALF_PI and abs(q[2]) < HALF_PI and abs(q[3]) < HALF_PI \
                    and abs(q[4]) < HALF_PI and abs(q[5]) < HALF_PI:
                return 0
            return UNREACHABLE
        for j in range(6):
            for i in range(6):
                qj[i] = q[i]
            qj[j] += EPS
            forward(qj, sh, ch, px, py, G, Pj)
            for w in range(6):
                A[w, j] = ((Pj[w, 2] - P[w, 2]) - gx[w] * (Pj[w, 0] - P[w, 0]) - gy[w] * (Pj[w, 1] - P[w, 1])) / EPS
        for w in range(6):
            e[w] = -e[w]
        if not _solve6(A, e, d):
            return UNREACHABLE
        # Keep each step modest so a far first guess cannot fling the linkage over.
        scale = 1.0
        for j in range(1, 6):
            if abs(d[j]) * scale > 0.2:
                scale = 0.2 / abs(d[j])
        for j in range(6):
            q[j] += scale * d[j]
    return UNREACHABLE


@nb.njit(**JIT)
def solve_exact(z, zmax, relief, x0, y0, dx, dy, xs, ys, heading, G, bxs, bys, bzb, limits,
                out, wheel_z, flags):
    """Exact poses for every (xs, ys, heading [rad]) into ``out`` (9, n)."""
    q = np.empty(6)
    P = np.empty((6, 3))
    work = np.empty((16, 6))
    for k in range(xs.size):
        px, py = xs[k], ys[k]
        sh, ch = math.sin(heading[k]), math.cos(heading[k])
        flag, pose, heights, _, _ = first_guess(z, x0, y0, dx, dy, px, py, sh, ch, G)
        if flag == 0:
            for j in range(6):
                q[j] = pose[j]
        else:
            # No small-angle pose to start from: start level at the mean valid wheel height.
            acc, n = 0.0, 0
            for w in range(6):
                if heights[w] == heights[w]:
                    acc += heights[w]
                    n += 1
            if n == 0:
                flags[k] = OFF_TERRAIN
                out[:, k] = NAN
                wheel_z[k, :] = NAN
                continue
            q[:] = 0.0
            q[0] = acc / n - G[G_WZ]
        flag = newton(z, x0, y0, dx, dy, px, py, sh, ch, G, q, P, work)
        if flag != 0:
            flags[k] = flag
            out[:, k] = NAN
            wheel_z[k, :] = NAN
            continue
        for w in range(6):
            wheel_z[k, w] = P[w, 2]
        cx = (P[0, 0], P[1, 0], P[2, 0], P[3, 0], P[4, 0], P[5, 0])
        cy = (P[0, 1], P[1, 1], P[2, 1], P[3, 1], P[4, 1], P[5, 1])
        R = rotation(sh, ch, q[1], q[2])
        clear, step, tilt = clearance_and_step(zmax, relief, x0, y0, dx, dy, px, py, sh, ch, q[0], R, False,
                                               bxs, bys, bzb, cx, cy)
        flags[k] = limit_flags(tilt, q[3], q[4], q[5], clear, step, limits)
        store(k, out, q[0], q[1], q[2], tilt, q[3], q[4], q[5], clear, step)
