"""Predicted against executed: the residuals of one drive, over distance, and their summary."""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .schedule import Schedule
from .track import project_onto_path, wrap_deg

#: The attitude and linkage columns compared where both the plan and the telemetry have them.
POSE_COLUMNS = ("pitch_deg", "roll_deg", "rocker_left_deg", "rocker_right_deg", "bogie_left_deg", "bogie_right_deg")
#: Every residual column, in the order plots and tables show them.
RESIDUALS = ("along_m", "cross_m", "heading_deg") + POSE_COLUMNS


@dataclass(frozen=True)
class Comparison:
    """The residuals of a drive (executed − predicted), one row per telemetry sample.

    ``columns``: ``t_s``, ``s`` (the executed position's distance along the plan, m) and each name of
    :data:`RESIDUALS` (NaN where it is not defined: no schedule for ``along_m``, a column the
    telemetry lacks, or a pose compared while the rover turns in place). ``summary``: per residual
    ``{rms, max_abs, samples}``. ``final``: the end of the drive against the end of the plan.
    """

    columns: dict[str, np.ndarray]
    summary: dict[str, dict]
    final: dict = field(default_factory=dict)


def compare(executed: Mapping, planned: Mapping, schedule: Schedule | None = None, progress=None,
            turning_tolerance_deg: float = 5.0) -> Comparison:
    """Compare an executed drive with its plan.

    Parameters
    ----------
    executed : mapping of str to array_like
        Telemetry columns (``t_s, x, y, heading_deg`` and any of :data:`POSE_COLUMNS`; docs/telemetry.md).
    planned : mapping of str to array_like
        The plan's simulation samples (``s, x, y, heading_deg`` and the pose columns; design.md §5.1).
    schedule : Schedule, optional
        The predicted progress in time (from the command sequence). Without it (and without
        ``progress``) the along-track residual over time is undefined (NaN); the final along-track
        error is still given.
    progress : array_like, optional
        The rover's own idea of how far along it is at each sample (m): its wheel odometry projected
        onto the horizontal (:func:`wits.slip.odometry`). Where given it is the prediction the
        position is compared with, whatever the timing: a rover that paused or steered longer than
        the schedule said is not "behind", only a rover that slipped is. The heading is then compared
        with the path's where the odometry says the rover is, while it drives (not while it stands, steers
        or turns in place).
    turning_tolerance_deg : float
        Poses are compared only where the executed heading is within this of the path's own heading
        (elsewhere the rover turns in place, and the plan's pose at that spot faces another way).

    Returns
    -------
    Comparison

    Examples
    --------
    A drive 0.2 m left of a straight northward plan, 5 % short at every instant:

    >>> plan = {"s": np.array([0.0, 10.0]), "x": np.zeros(2), "y": np.array([0.0, 10.0]),
    ...         "heading_deg": np.zeros(2)}
    >>> t = np.linspace(0.0, 100.0, 11)
    >>> drive = {"t_s": t, "x": np.full(11, -0.2), "y": 0.095 * t, "heading_deg": np.zeros(11)}
    >>> result = compare(drive, plan, Schedule(t_s=[0.0, 100.0], s=[0.0, 10.0], heading_deg=[0.0, 0.0]))
    >>> round(result.summary["cross_m"]["rms"], 3), round(result.final["along_m"], 3)
    (0.2, -0.5)
    """
    ex = _columns(executed, ("t_s", "x", "y", "heading_deg"), "executed")
    plan = _columns(planned, ("s", "x", "y", "heading_deg"), "planned")
    s, cross, _ = project_onto_path(plan["x"], plan["y"], ex["x"], ex["y"])
    plan_heading = _interp_heading(s, plan["s"], plan["heading_deg"])
    columns = {"t_s": ex["t_s"], "s": s, "cross_m": cross}
    if progress is not None:
        odo = np.asarray(progress, dtype=float).ravel()
        if odo.shape != s.shape:
            raise InputError("progress must have one value per executed sample", field="progress")
        columns["along_m"] = s - odo
        heading = wrap_deg(ex["heading_deg"] - _interp_heading(odo, plan["s"], plan["heading_deg"]))
        columns["heading_deg"] = np.where(_standing(ex["t_s"], odo), np.nan, heading)
    elif schedule is not None:
        predicted_s, predicted_heading = schedule.at(ex["t_s"])
        columns["along_m"] = s - predicted_s
        columns["heading_deg"] = wrap_deg(ex["heading_deg"] - predicted_heading)
    else:
        columns["along_m"] = np.full(len(s), np.nan)
        columns["heading_deg"] = wrap_deg(ex["heading_deg"] - plan_heading)
    driving = np.abs(wrap_deg(ex["heading_deg"] - plan_heading)) <= turning_tolerance_deg
    for name in POSE_COLUMNS:
        if name in executed and name in planned:
            got = np.asarray(executed[name], dtype=float)
            want = np.interp(s, plan["s"], np.asarray(planned[name], dtype=float))
            columns[name] = np.where(driving, got - want, np.nan)
        else:
            columns[name] = np.full(len(s), np.nan)
    columns = {k: columns[k] for k in ("t_s", "s") + RESIDUALS}
    return Comparison(columns, {name: _stats(columns[name]) for name in RESIDUALS},
                      _final(ex, plan, schedule))


def _final(ex, plan, schedule) -> dict:
    """The executed end against the planned end, in the frame of the plan's last heading."""
    end_heading = float(schedule.heading_deg[-1] % 360.0) if schedule is not None else float(plan["heading_deg"][-1])
    dx, dy = ex["x"][-1] - plan["x"][-1], ex["y"][-1] - plan["y"][-1]
    h = np.radians(end_heading)
    ux, uy = np.sin(h), np.cos(h)  # compass heading: clockwise from +y (§3.4)
    return {"position_error_m": float(np.hypot(dx, dy)), "along_m": float(dx * ux + dy * uy),
            "cross_m": float(-dx * uy + dy * ux),
            "heading_deg": float(wrap_deg(ex["heading_deg"][-1] - end_heading)),
            "executed": {"x": float(ex["x"][-1]), "y": float(ex["y"][-1]), "heading_deg": float(ex["heading_deg"][-1] % 360.0)},
            "predicted": {"x": float(plan["x"][-1]), "y": float(plan["y"][-1]), "heading_deg": end_heading}}


def _standing(t, odo, window_s: float = 1.0):
    """Samples where the odometry stands still (< 1 mm/s over a window of ``window_s`` about each): the
    rover stops, steers or turns in place, and the path's heading at its spot is no prediction of its
    own."""
    lo = np.searchsorted(t, t - window_s / 2)
    hi = np.clip(np.searchsorted(t, t + window_s / 2, side="right") - 1, 0, len(t) - 1)
    dt = np.maximum(t[hi] - t[lo], 1e-9)
    return (np.abs(odo[hi] - odo[lo]) / dt < 1e-3) | (hi == lo)


def _stats(values) -> dict:
    v = values[np.isfinite(values)]
    if len(v) == 0:
        return {"rms": None, "max_abs": None, "samples": 0}
    return {"rms": float(np.sqrt(np.mean(v * v))), "max_abs": float(np.max(np.abs(v))), "samples": int(len(v))}


def _interp_heading(s, at_s, heading_deg):
    """Headings along the path at distances ``s``, interpolated the short way round."""
    unwrapped = np.degrees(np.unwrap(np.radians(np.asarray(heading_deg, dtype=float))))
    return np.interp(s, at_s, unwrapped) % 360.0


def _columns(data: Mapping, names, what: str) -> dict:
    out = {}
    for name in names:
        if name not in data:
            raise InputError(f"the {what} drive has no column {name!r}", field=f"{what}.{name}")
        out[name] = np.asarray(data[name], dtype=float).ravel()
    n = {len(v) for v in out.values()}
    if len(n) != 1 or n == {0}:
        raise InputError(f"the {what} columns must be non-empty and of one length", field=what)
    if not all(np.isfinite(v).all() for v in out.values()):
        raise InputError(f"the {what} columns {', '.join(names)} must be finite", field=what)
    return out
