"""From a route and its simulation to a :class:`~wits.commands.schema.CommandSequence` (docs/commands.md).

The simulation (:func:`wits.simulate`) has already checked everything: the samples along each leg
(hazard class, margins, pose flags) and the turns in place at the waypoints (``result.turns``, the
first one from the start heading). This module only cuts that into commands, each with its
predicted poses, its duration at the rover's nominal rates, and its checks.
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..rover.flags import NO_POSE, VIOLATIONS, PoseFlag
from ..rover.geometry import RoverGeometry, pivot_rate_deg_s
from ..rovers import resolve
from ..traverse.path import as_waypoints, compass_heading
from ..traverse.result import CLASSES, SimulationResult
from ..traverse.turns import turn_angles
from .schema import Check, CommandSequence, DriveCommand, Pose, Totals, TurnCommand

MIN_TURN_DEG = 0.5  # a smaller turn is left to the rover's heading control, not commanded


def nominal_rates(geometry: RoverGeometry) -> tuple[float, float]:
    """``(drive_speed_mps, turn_rate_deg_s)`` of a rover: its own, the rate derived from the speed when
    it gives none (:func:`~wits.rover.geometry.pivot_rate_deg_s`). A rover without a speed is an
    :class:`~wits.InputError` naming ``rover.drive_speed_mps``.

    Examples
    --------
    >>> import wits
    >>> nominal_rates(wits.rovers.get("m2020"))
    (0.042, 1.382)
    """
    speed = geometry.drive_speed_mps
    if speed is None:
        raise InputError(f"rover {geometry.key!r} has no drive_speed_mps: a command's duration needs one",
                         field="rover.drive_speed_mps")
    rate = geometry.turn_rate_deg_s
    if rate is None:
        rate = pivot_rate_deg_s(speed, geometry.wheel_positions()[:, :2])
    return float(speed), float(rate)


def _flag_names(bits: int) -> list[str]:
    return [f.name.lower() for f in PoseFlag if bits & f and f & (VIOLATIONS | NO_POSE)]


def _margin(value) -> float | None:
    return float(value) if np.isfinite(value) else None


def _hazard_check(cls: str, margin: float | None, nearest: int, where: str) -> Check:
    if margin is None:
        return Check(name="hazard_margin", passed=True, detail="no hazard zones")
    return Check(name="hazard_margin", passed=cls == "safe",
                 detail=f"{cls}: smallest margin {margin:.2f} m {where}, to hazard {nearest}")


def _pose_check(raised: list[str], spans: dict[str, tuple[float, float]] | None = None) -> Check:
    if not raised:
        return Check(name="pose_limits", passed=True, detail="within the rover's limits")
    if spans:
        words = [f"{n} at s {spans[n][0]:.2f}-{spans[n][1]:.2f} m" for n in raised]
    else:
        words = [f"{n} during the sweep" for n in raised]
    return Check(name="pose_limits", passed=False, detail="raised: " + ", ".join(words))


def _legs(samples, n_legs: int) -> dict[str, np.ndarray]:
    """Per leg: the worst class code, the smallest margin and its hazard, the flags raised (numpy reductions
    over each leg's samples; a leg owns the samples that start it, docs/design.md §6.2)."""
    leg = np.asarray(samples["leg"])
    if leg.size == 0 or int(leg.max()) != n_legs - 1:
        raise InputError(f"the simulation has {int(leg.max()) + 1 if leg.size else 0} legs, the route {n_legs}",
                         field="result")
    starts = np.searchsorted(leg, np.arange(n_legs))
    hazard = np.asarray(samples["hazard_class"])
    code = (hazard == "risky") * 1 + (hazard == "collision") * 2  # the rank in CLASSES
    margin = np.asarray(samples["margin_m"], dtype=float)
    lowest = np.minimum.reduceat(margin, starts)
    ends = np.append(starts[1:], leg.size)
    at = np.array([s + int(np.argmin(margin[s:e])) for s, e in zip(starts, ends)])
    return {"class": np.maximum.reduceat(code, starts), "margin": lowest,
            "nearest": np.asarray(samples["nearest_hazard"])[at],
            "flags": np.bitwise_or.reduceat(np.asarray(samples["flags"]), starts), "starts": starts, "ends": ends}


def _flag_spans(samples, start: int, end: int, raised: list[str]) -> dict[str, tuple[float, float]]:
    s, flags = np.asarray(samples["s"]), np.asarray(samples["flags"])[start:end]
    out = {}
    for name in raised:
        hit = np.flatnonzero(flags & PoseFlag[name.upper()]) + start
        out[name] = (float(s[hit[0]]), float(s[hit[-1]]))
    return out


def build_sequence(result: SimulationResult, rover, waypoints, start_heading_deg: float | None = None, *,
                   plan_id: int | None = None, revision: int | None = None) -> CommandSequence:
    """The command sequence of a route, from its simulation.

    Parameters
    ----------
    result : SimulationResult
        :func:`wits.simulate` (or an object with its ``samples`` and ``turns``) of these ``waypoints`` with this ``rover`` and, if given, this
        ``start_heading_deg`` (its first turn is checked there).
    rover : str, dict or RoverGeometry
    waypoints : sequence of (x, y)
    start_heading_deg : float, optional
        The rover's heading at the first waypoint; absent, it faces the first leg.
    plan_id, revision : int, optional
        The stored plan the route is, written into the sequence.

    Examples
    --------
    >>> import numpy as np, wits
    >>> flat = wits.Terrain.from_array(np.zeros((200, 200)), cell_size=0.1)
    >>> route = [(5, 5), (5, 15)]
    >>> seq = build_sequence(wits.simulate(flat, "m2020", route, step=0.5, start_heading_deg=350), "m2020",
    ...                      route, 350)
    >>> [(c.kind, c.angle_deg if c.kind == "turn" else c.distance_m) for c in seq.commands]
    [('turn', 10.0), ('drive', 10.0)]
    """
    geometry = resolve(rover)
    speed, rate = nominal_rates(geometry)
    pts = as_waypoints(waypoints)
    delta = np.diff(pts, axis=0)
    lengths = np.hypot(delta[:, 0], delta[:, 1])
    headings = compass_heading(delta[:, 0], delta[:, 1])
    start_heading = None if start_heading_deg is None else float(start_heading_deg) % 360.0
    before = np.concatenate([[headings[0] if start_heading is None else start_heading], headings[:-1]])
    angles = turn_angles(before, headings)
    legs = _legs(result.samples, len(lengths))
    turns = {t["waypoint"]: t for t in result.turns}

    commands, t, heading = [], 0.0, float(before[0])
    start = Pose(x=float(pts[0, 0]), y=float(pts[0, 1]), heading_deg=heading, t_s=0.0)
    for k in range(len(lengths)):
        x, y = float(pts[k, 0]), float(pts[k, 1])
        if abs(angles[k]) >= MIN_TURN_DEG:
            record = turns.get(k)
            if record is None:
                raise InputError(f"the simulation has no turn at waypoint {k}; simulate with the same "
                                 "start_heading_deg", field="start_heading_deg" if k == 0 else "result")
            duration = abs(float(angles[k])) / rate
            margin = _margin(record["margin_m"])
            commands.append(TurnCommand(
                kind="turn", index=len(commands), leg=k, waypoint=k, angle_deg=float(angles[k]),
                direction="clockwise" if angles[k] > 0 else "counterclockwise", rate_deg_s=rate,
                start=Pose(x=x, y=y, heading_deg=heading, t_s=t),
                end=Pose(x=x, y=y, heading_deg=float(headings[k]), t_s=t + duration), duration_s=duration,
                hazard_class=record["class"], margin_m=margin, flags=list(record["flags"]),
                checks=[_hazard_check(record["class"], margin, record["nearest_hazard"], "over the sweep"),
                        _pose_check(list(record["flags"]))]))
            t += duration
        heading = float(headings[k])
        duration = float(lengths[k]) / speed
        cls, margin = str(CLASSES[legs["class"][k]]), _margin(legs["margin"][k])
        raised = _flag_names(int(legs["flags"][k]))
        spans = _flag_spans(result.samples, int(legs["starts"][k]), int(legs["ends"][k]), raised)
        commands.append(DriveCommand(
            kind="drive", index=len(commands), leg=k, distance_m=float(lengths[k]), speed_mps=speed,
            start=Pose(x=x, y=y, heading_deg=heading, t_s=t),
            end=Pose(x=float(pts[k + 1, 0]), y=float(pts[k + 1, 1]), heading_deg=heading, t_s=t + duration),
            duration_s=duration, hazard_class=cls, margin_m=margin, flags=raised,
            checks=[_hazard_check(cls, margin, int(legs["nearest"][k]), "along the leg"),
                    _pose_check(raised, spans)]))
        t += duration
    return CommandSequence(
        plan_id=plan_id, revision=revision, rover=geometry.key, drive_speed_mps=speed, turn_rate_deg_s=rate,
        start_heading_deg=start_heading, waypoints=[{"x": float(px), "y": float(py)} for px, py in pts],
        start=start, end=commands[-1].end, commands=commands, totals=_totals(commands))


def _totals(commands) -> Totals:
    ranks = [list(CLASSES).index(c.hazard_class) for c in commands]
    return Totals(
        distance_m=float(sum(c.distance_m for c in commands if c.kind == "drive")),
        turn_deg=float(sum(abs(c.angle_deg) for c in commands if c.kind == "turn")),
        duration_s=float(sum(c.duration_s for c in commands)), worst_class=str(CLASSES[max(ranks)]),
        commands=len(commands), turns=sum(c.kind == "turn" for c in commands),
        drives=sum(c.kind == "drive" for c in commands),
        failed_checks=sum(not check.passed for c in commands for check in c.checks))


def sequence_for(terrain, rover, waypoints, hazards=(), *, start_heading_deg: float | None = None,
                 plan_id: int | None = None, revision: int | None = None, **settings) -> CommandSequence:
    """Simulate the route (:func:`wits.simulate`, with ``settings``: step, distances, mode) and make its
    command sequence (:func:`build_sequence`).

    Examples
    --------
    >>> import numpy as np, wits
    >>> flat = wits.Terrain.from_array(np.zeros((200, 200)), cell_size=0.1)
    >>> sequence_for(flat, "mer", [(5, 5), (9, 8)], step=0.5).totals.duration_s
    100.0
    """
    from ..traverse.drive import simulate  # the pose solvers: loaded when a sequence is first made

    result = simulate(terrain, rover, waypoints, hazards, start_heading_deg=start_heading_deg, **settings)
    return build_sequence(result, rover, waypoints, start_heading_deg, plan_id=plan_id, revision=revision)
