"""The rocker-bogie linkage packed into a tuple of numbers for the compiled solvers.

Kept apart from the pydantic model so the kernels see only numbers, and so
the packing (which wheel the rocker carries, belly sample grid, limits in
radians) happens once per solve, not once per pose.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .geometry import RoverGeometry

MIDDLE_REAR, FRONT_MIDDLE = 0, 1


class Linkage(NamedTuple):
    geometry: tuple       # G: the chain's numbers, see `pack` (a tuple: no reference counting per pose)
    belly_x: np.ndarray   # belly-pan sample points (body frame)
    belly_y: np.ndarray
    belly_z: float
    limits: tuple         # tilt, rocker, bogie [rad], min clearance, max wheel step [m]


# Positions in the geometry tuple G handed to the kernels.
(G_WX0, G_WX1, G_WX2, G_WY0, G_WY1, G_WY2, G_WZ, G_BX, G_BZ, G_RADIUS, G_YEFF, G_RLEN, G_C0, G_S0,
 G_W0, G_W1, G_W2, G_CARRIES) = range(18)


BELLY_SPACING_M = 0.4  # belly sample spacing for rovers of MSL size; scaled by wheel radius below


def belly_grid(body, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Belly-pan sample points at most ``spacing`` apart, edges included."""
    nx = max(math.ceil((body.x_max - body.x_min) / spacing) + 1, 2)
    ny = max(math.ceil(2 * body.y_half / spacing) + 1, 2)
    gx, gy = np.meshgrid(np.linspace(body.x_min, body.x_max, nx), np.linspace(-body.y_half, body.y_half, ny))
    return np.ascontiguousarray(gx.ravel()), np.ascontiguousarray(gy.ravel())


def belly_window(spacing: float, cell_size: float) -> int:
    """Odd window (cells) of the terrain maximum read at each belly sample.

    One spacing plus a cell wide, so the windows of neighbouring samples
    overlap and every terrain cell under the belly lies in some window.
    """
    if spacing <= cell_size:  # samples closer than cells already read every cell
        return 1
    k = math.ceil(spacing / cell_size) + 1
    return k if k % 2 else k + 1


def belly_spacing(rover: RoverGeometry) -> float:
    return BELLY_SPACING_M * rover.wheel_radius / 0.25


def pack(rover: RoverGeometry) -> Linkage:
    """The numbers the kernels need for ``rover``, computed once per solve."""
    left = rover.wheel_positions()[:3]
    wx, wy, wz = left[:, 0], left[:, 1], left[:, 2]
    carries = MIDDLE_REAR if rover.bogie_carries == "middle_rear" else FRONT_MIDDLE
    bx, bz = rover.bogie_pivot.x, rover.bogie_pivot.z
    fore, aft, own = (1, 2, 0) if carries == MIDDLE_REAR else (0, 1, 2)
    # Rocker link, fore end minus aft end: length and nominal (cos, sin).
    if carries == MIDDLE_REAR:
        ex, ez, x_fore, x_aft = wx[own] - bx, wz[own] - bz, wx[own], bx
    else:
        ex, ez, x_fore, x_aft = bx - wx[own], bz - wz[own], bx, wx[own]
    r_len = math.hypot(ex, ez)
    # Linearised, each rocker pivot height is a fixed weighted mean of its
    # side's three axle heights; the same weights applied to the wheels' y
    # give where that height is measured across the rover, i.e. the lever arm
    # for roll (docs/design.md §5), and they give the first roll estimate.
    t = (bx - wx[aft]) / (wx[fore] - wx[aft])      # bogie pivot between its wheels
    u = (0.0 - x_aft) / (x_fore - x_aft)           # rocker pivot between link ends
    w_own = u if carries == MIDDLE_REAR else 1.0 - u
    weights = np.zeros(3)
    weights[own] = w_own
    weights[fore] = (1.0 - w_own) * t
    weights[aft] = (1.0 - w_own) * (1.0 - t)
    y_eff = float(weights @ wy)
    geometry = (*map(float, wx), *map(float, wy), float(wz[1]), float(bx), float(bz), float(rover.wheel_radius),
                y_eff, r_len, ex / r_len, ez / r_len, *map(float, weights), float(carries))
    belly_x, belly_y = belly_grid(rover.body, belly_spacing(rover))
    lim = rover.limits
    limits = (math.radians(lim.tilt_deg), math.radians(lim.rocker_deg), math.radians(lim.bogie_deg),
              float(lim.min_clearance_m), float(lim.max_wheel_step_m))
    return Linkage(geometry, belly_x, belly_y, float(rover.body.z_bottom), limits)
