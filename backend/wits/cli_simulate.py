"""``wits simulate``: a drive on a DEM file, locally (no server), with an exit code scripts can branch on.

Exit codes: 0 every sample safe and no pose-limit violation; 1 risky somewhere (no
collision, no violation); 2 a collision or any violation (a limit exceeded, no pose,
a turn in place that collides or exceeds a limit); 3 bad input (the message names
the file, line and field). Waypoint and hazard files are read by
:mod:`wits.interchange` (CSV with a header row, or GeoJSON Point features), the
same readers as the server's imports, and the poses CSV is its writer's.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from .errors import ImportRowsError, InputError, WitsError

EXIT_SAFE, EXIT_RISKY, EXIT_COLLISION, EXIT_BAD_INPUT = 0, 1, 2, 3
OPTION_OF = {"step": "--step", "safe_distance": "--safe-distance", "collision_distance": "--collision-distance",
             "mode": "--mode", "rover": "--rover", "path": "--terrain", "ortho": "--ortho"}


def add_parser(sub) -> None:
    """Register ``wits simulate`` on the ``wits`` command's subparsers."""
    p = sub.add_parser("simulate", help="simulate a drive on a DEM file and classify it (exit 0 safe, 1 risky, "
                                        "2 collision or limit violation, 3 bad input)",
                       description="Simulate a drive locally: poses, hazard margins, limits. "
                                   "Exit 0 safe, 1 risky, 2 collision or violation, 3 bad input.")
    p.add_argument("--terrain", required=True, metavar="DEM", help="DEM file (GeoTIFF/COG, PDS3, PDS4, ISIS3)")
    p.add_argument("--ortho", metavar="IMAGE", help="orthoimage of the DEM (checked, not needed for the drive)")
    p.add_argument("--rover", default="m2020", help="preset key (m2020, msl, mer, osr, sojourner) or a "
                                                    "geometry JSON file (default m2020)")
    p.add_argument("--waypoints", required=True, metavar="FILE", help="CSV (x,y header) or GeoJSON points/line")
    p.add_argument("--hazards", metavar="FILE", help="CSV (x,y,radius[,z][,comment]) or GeoJSON Point features")
    p.add_argument("--step", type=float, default=0.05, help="largest sampling interval along a leg [m] (0.05)")
    p.add_argument("--safe-distance", type=float, default=1.0, help="margin above which a sample is safe [m]")
    p.add_argument("--collision-distance", type=float, default=0.3, help="margin at or below which it collides")
    p.add_argument("--mode", choices=("small_angle", "exact"), default="exact",
                   help="pose solver (default exact; small_angle: the seed's faster approximation)")
    p.add_argument("--poses", metavar="OUT.csv", help="write every sample's pose and classification as CSV")
    p.add_argument("--json", action="store_true", help="print the result as JSON instead of text")
    p.set_defaults(handler=run)


def run(args) -> int:
    """Run ``wits simulate`` with parsed ``args``; bad input is printed here and answered with exit 3."""
    try:
        return _simulate(args)
    except ImportRowsError as exc:
        print(f"wits: {exc.message.split(';')[0]}:", file=sys.stderr)
        for row in exc.rows:
            where = f"line {row['line']}" if row.get("line") else "file"
            field = f" ({row['field']})" if row.get("field") else ""
            print(f"  {where}{field}: {row['message']}", file=sys.stderr)
    except WitsError as exc:
        field = OPTION_OF.get(exc.field, exc.field)
        print(f"wits: {field}: {exc.message}" if field else f"wits: {exc.message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _simulate(args) -> int:
    from .interchange import poses_csv
    from .terrain import Terrain
    from .traverse.drive import simulate

    terrain = Terrain.open(args.terrain, ortho=args.ortho)
    rover = _rover(args.rover)
    waypoints = _read(args.waypoints, "waypoints", terrain, "--waypoints")
    hazards = _read(args.hazards, "hazards", terrain, "--hazards") if args.hazards else []
    if len(waypoints) < 2:
        raise InputError(f"{args.waypoints}: needs at least two waypoints, found {len(waypoints)}",
                         field="--waypoints")
    result = simulate(terrain, rover, [(w["x"], w["y"]) for w in waypoints], hazards, step=args.step,
                      safe_distance=args.safe_distance, collision_distance=args.collision_distance, mode=args.mode)
    verdict, code = judge(result)
    if args.poses:
        try:
            Path(args.poses).write_text(poses_csv(result.samples), newline="")
        except OSError as exc:
            raise InputError(f"cannot write {args.poses}: {exc.strerror}", field="--poses") from None
    if args.json:
        print(json.dumps(_finite(_as_json(args, rover, result, verdict, code)), indent=2))
    else:
        _print_summary(args, terrain, rover, len(waypoints), result, verdict, code)
    return code


def judge(result) -> tuple[str, int]:
    """The verdict and exit code of a simulation: its worst hazard class (turns included) and its violations."""
    collided = result.summary["worst_class"] == "collision"
    violated = bool(result.violations) or any(t["flags"] for t in result.turns)
    if collided or violated:
        return " and ".join(w for w, on in (("collision", collided), ("violation", violated)) if on), EXIT_COLLISION
    return result.summary["worst_class"], EXIT_RISKY if result.summary["worst_class"] == "risky" else EXIT_SAFE


def _rover(value: str):
    from . import rovers

    path = Path(value)
    if value.endswith(".json") or path.is_file():
        if not path.is_file():
            raise InputError(f"{value}: no such file", field="--rover")
        try:
            return rovers.from_json(path.read_text(encoding="utf-8"))
        except WitsError as exc:
            raise InputError(f"{value}: {exc}", field="--rover") from None
    return rovers.get(value)


def _read(name: str, kind: str, terrain, option: str) -> list[dict]:
    """Hazards or waypoints from a CSV or GeoJSON file, by the server's import rules (format by name/content)."""
    from .interchange import read_points

    path = Path(name)
    if not path.is_file():
        raise InputError(f"{name}: no such file", field=option)
    return read_points(path.read_bytes(), kind, filename=name, bounds=terrain.bounds, crs=terrain.crs)


def _as_json(args, rover, result, verdict: str, code: int) -> dict:
    return {"terrain": args.terrain, "rover": rover.key, "mode": args.mode, "verdict": verdict, "exit_code": code,
            "summary": result.summary,
            "segments": [{"start_s": a, "end_s": b, "class": c} for a, b, c in result.segments],
            "violations": result.violations, "turns": result.turns, "poses": args.poses}


def _finite(value):
    """JSON has no infinities (a margin with no hazard at all): they become null, as in the REST API."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def _print_summary(args, terrain, rover, n_waypoints: int, result, verdict: str, code: int) -> None:
    import numpy as np

    s = result.summary
    rows, cols = terrain.shape
    print(f"terrain      {args.terrain}: {cols} x {rows} cells of {terrain.cell_size:g} m")
    print(f"rover        {rover.key} ({rover.name}), {args.mode} solver")
    print(f"path         {n_waypoints} waypoints, {s['length_m']:.2f} m in {s['samples']} samples")
    for c in ("safe", "risky", "collision"):
        print(f"{c:<12} {s[f'{c}_m']:8.2f} m")
    samples = result.samples
    for a, b, c in result.segments:
        note = ""
        if c != "safe":
            inside = np.flatnonzero((samples.s >= a) & (samples.s <= b))
            k = inside[np.argmin(samples.margin_m[inside])]
            hazard = result.hazards[int(samples.nearest_hazard[k])]
            label = f' "{hazard.comment}"' if hazard.comment else ""
            note = f"  hazard at ({hazard.x:.2f}, {hazard.y:.2f}){label}, margin {samples.margin_m[k]:.2f} m"
        print(f"  {a:8.2f} - {b:8.2f} m  {c}{note}")
    if result.violations:
        print("violations")
        for v in result.violations:
            print(f"  {v['start_s']:8.2f} - {v['end_s']:8.2f} m  {v['flag']}")
    else:
        print("violations   none")
    for t in result.turns:
        if t["class"] != "safe" or t["flags"]:
            flags = f", {', '.join(t['flags'])}" if t["flags"] else ""
            print(f"turn         at waypoint {t['waypoint']} ({t['s']:.2f} m): {t['angle_deg']:+.0f} deg in place, "
                  f"{t['class']} (margin {t['margin_m']:.2f} m){flags}")
    print(f"verdict      {verdict} (exit {code})")
    if args.poses:
        print(f"poses        {args.poses} ({len(samples)} rows)")
