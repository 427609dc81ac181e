"""``wits.simulate``: sample a drive, solve its poses and classify it (docs/design.md §6–7)."""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..rover.flags import NO_POSE, VIOLATIONS, PoseFlag
from ..rover.poses import MODES, solve_poses
from ..rovers import resolve
from ..terrain.grid import Terrain
from ..validation import finite_float
from .hazards import FilledHazards, HazardIndex, as_hazards
from .path import sample_path
from .result import CLASSES, Columns, SimulationResult, classify  # noqa: F401 (their former home)
from .settings import check_distances
from .spans import masked_spans, merge_spans, sample_bounds
from .turns import check_turns


def checked_drive(terrain, rover, mode: str, safe_distance, collision_distance):
    """The checks every drive starts with (:func:`simulate`, :func:`wits.repair_route`): the terrain, the
    rover (resolved to its geometry), the solver mode and the two distances; returns
    ``(geometry, safe_distance, collision_distance)`` or raises :class:`wits.InputError` naming the field.

    Examples
    --------
    >>> import numpy as np, wits
    >>> flat = wits.Terrain.from_array(np.zeros((10, 10)), cell_size=0.1)
    >>> geometry, safe, collision = checked_drive(flat, "msl", "exact", 1.0, 0.3)
    >>> geometry.wheel_radius, safe, collision
    (0.25, 1.0, 0.3)
    """
    if not isinstance(terrain, Terrain):
        raise InputError("must be a wits.Terrain", field="terrain")
    geometry = resolve(rover)
    if mode not in MODES:
        raise InputError(f"must be one of {', '.join(MODES)}, got {mode!r}", field="mode")
    safe, collision = check_distances(safe_distance, collision_distance)
    return geometry, safe, collision


def simulate(terrain: Terrain, rover, waypoints, hazards=(), step: float = 0.05, safe_distance: float = 1.0,
             collision_distance: float = 0.3, mode: str = "exact",
             start_heading_deg: float | None = None) -> SimulationResult:
    """Simulate a drive through ``waypoints`` and classify it against ``hazards``.

    Parameters
    ----------
    terrain : Terrain
    rover : str, dict or RoverGeometry
        A preset key (``"m2020"``), a geometry, or its JSON.
    waypoints : sequence of (x, y)
        At least two; consecutive duplicates are dropped.
    hazards : sequence of Hazard or dict
    step : float
        Largest sampling interval along a leg [m].
    safe_distance, collision_distance : float
        Margins [m] separating safe / risky / collision.
    mode : {"exact", "small_angle"}
        The pose solver: ``"exact"`` (the default) solves the linkage's closure equations;
        ``"small_angle"`` is the seed's linearised method, 2–8× faster, whose error grows with tilt
        (docs/engine.md "Small angle against exact"). ``summary["mode"]`` says which one ran.
    start_heading_deg : float, optional
        The rover's compass heading at the first waypoint. Given, the turn in place from it to the
        first leg is checked like any other (a ``turns`` record at waypoint 0); absent, the rover is
        taken to face the first leg already.

    Examples
    --------
    >>> import numpy as np, wits
    >>> flat = wits.Terrain.from_array(np.zeros((200, 200)), cell_size=0.1)
    >>> r = wits.simulate(flat, "m2020", [(5, 10), (15, 10)], [wits.Hazard(x=10, y=12.5, radius=0.5)],
    ...                   step=0.1)
    >>> [c for _, _, c in r.segments]
    ['safe', 'risky', 'safe']
    """
    geometry, safe, collision = checked_drive(terrain, rover, mode, safe_distance, collision_distance)
    zones = as_hazards(hazards)
    path = sample_path(waypoints, step)
    poses = solve_poses(terrain, geometry, path.x, path.y, path.heading_deg, mode=mode)

    zones = FilledHazards(zones, terrain)
    index = HazardIndex(zones.x, zones.y, zones.radius)
    margin, nearest = index.margins(path.x, path.y, path.heading_deg, geometry.footprint())
    hazard_class = classify(margin, safe, collision)

    columns = {"s": path.s}
    for name, values in poses.columns().items():
        columns[name] = values
        if name == "z":  # beside the body's height, the ground's under it (NaN off the terrain)
            columns["ground_z"] = terrain.height(path.x, path.y)
    samples = Columns(**columns, margin_m=margin, hazard_class=hazard_class, nearest_hazard=nearest, leg=path.leg)
    segments = merge_spans(path.s, hazard_class)
    violations = [
        {"start_s": a, "end_s": b, "flag": flag.name.lower()}
        for flag in PoseFlag
        for a, b in masked_spans(path.s, (poses.flags & flag) != 0)
    ]
    violations.sort(key=lambda v: (v["start_s"], v["flag"]))
    turns = check_turns(terrain, geometry, path, index, lambda m: classify(m, safe, collision), mode,
                        _heading(start_heading_deg))
    summary = {**_summary(path.s, hazard_class, poses.flags, turns), "mode": mode}
    return SimulationResult(samples, segments, violations, summary, zones, turns)


def _heading(value) -> float | None:
    """A start heading as a finite number of degrees in [0, 360), or None; else an InputError naming it."""
    if value is None:
        return None
    return finite_float(value, "start_heading_deg") % 360.0


def _summary(s, hazard_class, flags, turns) -> dict:
    covered = np.diff(sample_bounds(s))
    totals = {f"{c}_m": float(covered[hazard_class == c].sum()) for c in CLASSES}
    per_flag = {f.name.lower(): int(((flags & f) != 0).sum()) for f in PoseFlag}
    return {
        "length_m": float(s[-1] - s[0]),
        **totals,
        "samples": int(len(s)),
        "violations": int(((flags & (VIOLATIONS | NO_POSE)) != 0).sum()),
        "flag_counts": per_flag,
        # The worst class anywhere on the drive, turns in place included.
        "worst_class": str(CLASSES[max((list(CLASSES).index(c) for c in
                                        set(hazard_class.tolist()) | {t["class"] for t in turns}), default=0)]),
        "turns": {"count": len(turns), "risky": sum(t["class"] == "risky" for t in turns),
                  "collision": sum(t["class"] == "collision" for t in turns),
                  "violations": sum(bool(t["flags"]) for t in turns)},
    }
