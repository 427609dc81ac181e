"""Slip as a drive's telemetry shows it, and the slope it was driving on."""
from __future__ import annotations

import numpy as np

from ..errors import InputError

WHEELS = ("left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear")


def commanded_speed(columns, wheel_radius: float):
    """The speed the wheels command (m/s): the mean of the six wheel rates times the wheel radius.

    A turn in place drives the two sides in opposite directions, so its mean is ~0 and it counts as
    no forward command. ``None`` when the telemetry has no wheel rates.

    Examples
    --------
    >>> cols = {f"wheel_rate_{w}_deg_s": np.array([0.0, 9.17]) for w in WHEELS}
    >>> commanded_speed(cols, 0.2625).round(4).tolist()
    [0.0, 0.042]
    """
    names = [f"wheel_rate_{w}_deg_s" for w in WHEELS]
    if not all(n in columns for n in names):
        return None
    rates = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    return np.radians(rates.mean(axis=1)) * wheel_radius


def odometry(columns, wheel_radius: float):
    """The rover's own progress at each sample (m): the wheels' mean turn times their radius, integrated
    from the first sample, as a rover that counts its wheels' turns believes it has come (a turn in
    place drives the sides in opposite directions and adds ~nothing). ``None`` without wheel rates.

    Examples
    --------
    >>> cols = {"t_s": np.array([0.0, 10.0, 20.0]), **{f"wheel_rate_{w}_deg_s": np.full(3, 9.17) for w in WHEELS}}
    >>> odometry(cols, 0.2625).round(3).tolist()
    [0.0, 0.42, 0.84]
    """
    speed = commanded_speed(columns, wheel_radius)
    if speed is None:
        return None
    t = np.asarray(columns["t_s"], dtype=float)
    v = np.nan_to_num(speed)
    return np.r_[0.0, np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))]


def measured_slip(t_s, x, y, heading_deg, speed_mps, window_s: float = 2.0, max_turn_deg: float = 2.0,
                  slope_deg=None):
    """Longitudinal slip per sample: 1 − (ground speed along the heading) / (commanded speed).

    Parameters
    ----------
    t_s, x, y, heading_deg : array_like, shape (n,)
        Telemetry (docs/telemetry.md).
    speed_mps : float or array_like
        The commanded speed: a scalar (the sequence's drive speed) or per sample
        (:func:`commanded_speed`).
    window_s : float
        The ground speed is the displacement over a window this long centred on the sample, so that
        position noise of a few centimetres does not become slip noise.
    max_turn_deg : float
        Samples whose window turns more than this are not straight driving: NaN.
    slope_deg : array_like, optional
        The slope along the heading at each sample, to measure slip on the surface: the horizontal
        speed divided by the slope's cosine (a wheel that rolls up 20° without slipping covers
        cos 20° = 94 % of its turn horizontally). Without it (what wits fits, docs/telemetry.md
        "Slip") slip is measured on the horizontal: the whole shortfall a drive by wheel odometry
        has against its horizontal leg, the cosine included, which is what a prediction needs.

    Returns
    -------
    ndarray, shape (n,)
        Slip; NaN where the rover was not commanded forward through the whole window, was turning, or
        the window falls off either end of the drive.

    Examples
    --------
    >>> t = np.arange(0, 100.0, 0.1)
    >>> slip = measured_slip(t, np.zeros_like(t), 0.9 * 0.042 * t, np.zeros_like(t), 0.042)
    >>> round(float(np.nanmedian(slip)), 6)
    0.1
    """
    t, x, y, h = (np.asarray(v, dtype=float).ravel() for v in (t_s, x, y, heading_deg))
    if not (len(t) == len(x) == len(y) == len(h)):
        raise InputError("t_s, x, y and heading_deg must be of one length", field="telemetry")
    v_cmd = np.broadcast_to(np.asarray(speed_mps, dtype=float), t.shape)
    lo = np.searchsorted(t, t - window_s / 2, side="left")
    hi = np.searchsorted(t, t + window_s / 2, side="right") - 1
    whole = (t - window_s / 2 >= t[0]) & (t + window_s / 2 <= t[-1]) & (hi > lo)
    lo, hi = np.where(whole, lo, 0), np.where(whole, hi, 0)
    dt = np.where(whole, t[hi] - t[lo], 1.0)
    rad = np.radians(h)
    v = ((x[hi] - x[lo]) * np.sin(rad) + (y[hi] - y[lo]) * np.cos(rad)) / dt
    if slope_deg is not None:
        v = v / np.cos(np.radians(np.broadcast_to(np.asarray(slope_deg, dtype=float), t.shape)))
    # forward through the whole window: the fewest commanded-forward samples in it must be all of them
    forward = np.isfinite(v_cmd) & (v_cmd > 1e-6)
    counts = np.r_[0, np.cumsum(forward)]
    all_forward = counts[hi + 1] - counts[lo] == hi - lo + 1
    turn = np.abs((h[hi] - h[lo] + 180.0) % 360.0 - 180.0)
    ok = whole & all_forward & (turn <= max_turn_deg)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(ok, 1.0 - v / np.where(forward, v_cmd, 1.0), np.nan)


def slope_along(terrain, x, y, heading_deg, base_m: float):
    """The terrain's slope along the heading (degrees, + uphill), over a baseline ``base_m`` long
    centred on each point (the rover's wheelbase: the slope its pitch follows).

    Examples
    --------
    >>> from wits.terrain import Terrain
    >>> plane = Terrain.from_array(np.tile(np.arange(100.0)[::-1, None] * 0.1, (1, 100)) * 0.1, 0.1)
    >>> round(float(slope_along(plane, 5.0, 5.0, 0.0, 2.0)), 3), round(float(slope_along(plane, 5.0, 5.0, 180.0, 2.0)), 3)
    (5.711, -5.711)
    """
    rad = np.radians(np.asarray(heading_deg, dtype=float))
    ux, uy = np.sin(rad) * base_m / 2, np.cos(rad) * base_m / 2
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    rise = terrain.height(x + ux, y + uy) - terrain.height(x - ux, y - uy)
    return np.degrees(np.arctan2(rise, base_m))
