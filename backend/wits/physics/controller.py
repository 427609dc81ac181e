"""The rover's controller: wheel rates and corner steering for a turn in place or a straight drive.

Pure functions of the geometry and the measured state, so that they can be tested alone. Yaw rates
here are counter-clockwise (about world z, radians per second); headings are compass degrees (§3.4),
so a clockwise turn (``angle_deg`` > 0) is a negative yaw rate.

A **turn in place** is done as MSL and M2020 do it: the four corner wheels are steered tangent to the
circle about the body origin, then every wheel rolls at the speed its centre has on that circle (the
middle wheels, not steered, roll at the along-track part of theirs). A **straight drive** has the
corner wheels straight and holds its heading by turning the two sides' wheels at slightly different
rates (a yaw rate proportional to the heading error).
"""
from __future__ import annotations

import math

import numpy as np

HEADING_GAIN = 0.5          # 1/s: yaw rate per radian of heading error while driving straight
MAX_YAW_FRACTION = 0.25     # the correction's wheel-speed difference at most this fraction of the speed
TURN_SLOWDOWN_DEG = 2.0     # a turn slows down linearly over its last degrees ...
TURN_DONE_DEG = 0.05        # ... and is done within this of its goal
STEER_RATE_DEG_S = 30.0     # corner steering actuators' slew rate (an assumption: docs/physics.md)
RATE_KI = 5.0               # 1/s: integral action of the wheel-rate loop, so that a wheel keeps its commanded
RATE_WINDUP = 0.2           # rate under load (a rover's motor controllers do); its integral is bounded (rad/s)


def wrap180(deg):
    """An angle in (−180, 180].

    Examples
    --------
    >>> wrap180(270.0), wrap180(-190.0), wrap180(180.0)
    (-90.0, 170.0, 180.0)
    """
    d = (np.asarray(deg, dtype=float) + 180.0) % 360.0 - 180.0
    d = np.where(d == -180.0, 180.0, d)
    return float(d) if np.ndim(d) == 0 else d


def turn_steering(wheels: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """Steering angles [rad] (about body z, > 0 to the left) of each wheel for a turn in place.

    ``wheels`` is (6, 3) in body frame; ``corners`` marks the steered wheels. Each corner wheel rolls
    along the tangent of the circle about the origin, kept within ±90° by rolling the other way.

    Examples
    --------
    >>> w = np.array([[1.0, 1.0, 0], [0, 1.0, 0], [-1.0, 1.0, 0], [1.0, -1.0, 0], [0, -1.0, 0], [-1.0, -1.0, 0]])
    >>> np.degrees(turn_steering(w, np.array([1, 0, 1, 1, 0, 1], bool))).round(6).tolist()
    [-45.0, 0.0, 45.0, 45.0, 0.0, -45.0]
    """
    x, y = wheels[:, 0], wheels[:, 1]
    a = np.arctan2(-x, y)                       # rolling direction (y, −x): the tangent, clockwise
    a = (a + math.pi / 2) % math.pi - math.pi / 2
    return np.where(corners, a, 0.0)


def wheel_speeds(wheels: np.ndarray, steer: np.ndarray, v: float, yaw: float) -> np.ndarray:
    """Ground speed [m/s] each wheel must roll at for body speed ``v`` (forward) and yaw rate ``yaw``.

    A wheel centre at body (x, y) moves at ``(v − yaw·y, yaw·x)``; its wheel rolls that velocity's
    part along its own direction ``(cos s, sin s)``.

    Examples
    --------
    >>> w = np.array([[1.0, 1.0, 0], [1.0, -1.0, 0]])
    >>> wheel_speeds(w, np.zeros(2), 1.0, 0.5).tolist()  # turning left: the right wheel is faster
    [0.5, 1.5]
    """
    vx = v - yaw * wheels[:, 1]
    vy = yaw * wheels[:, 0]
    return vx * np.cos(steer) + vy * np.sin(steer)


def turn_yaw(remaining_deg: float, rate_deg_s: float) -> float:
    """Yaw rate [rad/s, counter-clockwise] for a turn with ``remaining_deg`` (compass, > 0 clockwise) to go."""
    mag = abs(rate_deg_s) * min(1.0, max(abs(remaining_deg), TURN_DONE_DEG) / TURN_SLOWDOWN_DEG)
    return -math.copysign(math.radians(mag), remaining_deg)


def hold_yaw(error_deg: float, speed: float, half_track: float) -> float:
    """Yaw rate [rad/s] that corrects a heading error (goal − measured, compass degrees) on a straight drive."""
    yaw = -HEADING_GAIN * math.radians(error_deg)
    cap = MAX_YAW_FRACTION * abs(speed) / half_track
    return max(-cap, min(cap, yaw))


def steer_towards(current: np.ndarray, goal: np.ndarray, dt: float) -> np.ndarray:
    """Steering angles moved towards ``goal`` at the slew rate for ``dt`` seconds."""
    step = math.radians(STEER_RATE_DEG_S) * dt
    return current + np.clip(goal - current, -step, step)
