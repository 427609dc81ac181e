"""Where the rover is expected at each waypoint once it slips, and how sure that is."""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from .model import NO_SLIP, SlipModel

#: The 95 % ellipse of a 2-D normal: sqrt of the chi-square quantile with two degrees of freedom.
K95 = float(np.sqrt(-2.0 * np.log(0.05)))
#: Error growth without drives to size it: variance per metre driven (m²/m), i.e. a standard deviation
#: of 5 % of a 10 m drive along the track and 2 % across it; MER's wheel odometry was good to a few
#: per cent on benign ground (Maimone et al. 2007, "Two years of visual odometry on the Mars
#: Exploration Rovers", J. Field Robotics 24(3)).
DEFAULT_GROWTH = (0.025, 0.004)


def growth_from_residuals(along_m, cross_m, distance_m, floor=(1e-4, 1e-4)) -> tuple[float, float]:
    """Variance growth per metre driven, along and across the track, from drives' final errors.

    Each drive i of length D_i that ended e_i off (after the slip model's correction) says
    ``var ≈ q·D``: q = mean(e_i² / D_i). A floor keeps a perfect few drives from promising certainty.

    Examples
    --------
    >>> growth_from_residuals([0.3, -0.3], [0.1, 0.1], [10.0, 10.0])
    (0.009, 0.001)
    """
    a, c, d = (np.asarray(v, dtype=float).ravel() for v in (along_m, cross_m, distance_m))
    keep = np.isfinite(a) & np.isfinite(c) & (d > 0.5)
    if not keep.any():
        return DEFAULT_GROWTH
    return (round(max(float(np.mean(a[keep] ** 2 / d[keep])), floor[0]), 12),
            round(max(float(np.mean(c[keep] ** 2 / d[keep])), floor[1]), 12))


def predict_waypoints(waypoint_s, samples, model: SlipModel = NO_SLIP, growth=DEFAULT_GROWTH) -> list[dict]:
    """The expected position of the rover at each waypoint of a plan, with its 95 % ellipse.

    Each leg is driven by odometry for its commanded length; the rover covers
    ``∫ (1 − slip(θ(s))) ds`` of it, θ the slope along the heading (the plan's pitch at its samples),
    and turns at the wrong place by the shortfall so far. The covariance grows by
    ``R diag(q_along, q_cross) Rᵀ · length`` per leg (``growth``, R the leg's heading).

    Parameters
    ----------
    waypoint_s : array_like, shape (k,)
        The distance along the plan of each waypoint (k ≥ 2; the first is the start).
    samples : mapping
        The plan's simulation samples: ``s, x, y, heading_deg, pitch_deg`` (design.md §5.1).
    model : SlipModel
    growth : (float, float)
        Variance growth per metre along and across the track (:func:`growth_from_residuals`).

    Returns
    -------
    list of dict
        Per waypoint: ``index, planned {x, y}, predicted {x, y}, shortfall_m`` (cumulative along the
        drive), ``slip`` (the leg's mean predicted slip, None for the start) and ``ellipse
        {semi_major_m, semi_minor_m, major_heading_deg}`` (the compass heading of the major axis).

    Examples
    --------
    >>> s = np.linspace(0, 10, 101)
    >>> plan = {"s": s, "x": np.zeros_like(s), "y": s, "heading_deg": np.zeros_like(s), "pitch_deg": np.full_like(s, 10.0)}
    >>> end = predict_waypoints([0.0, 10.0], plan, SlipModel(b=0.01))[-1]
    >>> end["predicted"], round(end["shortfall_m"], 3)
    ({'x': 0.0, 'y': 9.0}, 1.0)
    """
    ws = np.asarray(waypoint_s, dtype=float).ravel()
    s = np.asarray(samples["s"], dtype=float)
    if len(ws) < 2 or np.any(np.diff(ws) < 0):
        raise InputError("waypoints must be at least two, in drive order", field="waypoints")
    x, y, heading = (np.asarray(samples[k], dtype=float) for k in ("x", "y", "heading_deg"))
    pitch = np.nan_to_num(np.asarray(samples["pitch_deg"], dtype=float), nan=0.0)
    qa, qc = growth
    position = np.array([np.interp(ws[0], s, x), np.interp(ws[0], s, y)])
    cov = np.zeros((2, 2))
    shortfall = 0.0
    out = [_waypoint(0, position, position, 0.0, None, cov)]
    for k in range(1, len(ws)):
        leg = (s >= ws[k - 1]) & (s <= ws[k])
        length = ws[k] - ws[k - 1]
        if leg.sum() >= 2 and length > 0:
            kept = 1.0 - model.slip(pitch[leg])
            covered = float(np.trapezoid(kept, s[leg]))
            mid = (ws[k - 1] + ws[k]) / 2
            h = np.radians(heading[leg][np.argmin(np.abs(s[leg] - mid))])
            slip = 1.0 - covered / length
        else:
            covered, h, slip = length, 0.0, 0.0
        u = np.array([np.sin(h), np.cos(h)])  # compass heading, clockwise from +y (§3.4)
        position = position + covered * u
        shortfall += length - covered
        rot = np.array([[u[0], -u[1]], [u[1], u[0]]])  # columns: along, left
        cov = cov + rot @ np.diag([qa * length, qc * length]) @ rot.T
        planned = np.array([np.interp(ws[k], s, x), np.interp(ws[k], s, y)])
        out.append(_waypoint(k, planned, position, shortfall, slip, cov))
    return out


def _waypoint(index, planned, predicted, shortfall, slip, cov) -> dict:
    values, vectors = np.linalg.eigh(cov)
    major = vectors[:, 1]
    return {"index": index, "planned": {"x": float(planned[0]), "y": float(planned[1])},
            "predicted": {"x": round(float(predicted[0]), 9), "y": round(float(predicted[1]), 9)},
            "shortfall_m": float(shortfall), "slip": None if slip is None else float(slip),
            "ellipse": {"semi_major_m": K95 * float(np.sqrt(max(values[1], 0.0))),
                        "semi_minor_m": K95 * float(np.sqrt(max(values[0], 0.0))),
                        "major_heading_deg": float(np.degrees(np.arctan2(major[0], major[1])) % 180.0)}}
