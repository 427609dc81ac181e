"""``wits drive import|list|compare``: a plan's executed drives on a running wits server (docs/telemetry.md).

``wits drive import PLAN_ID FILE`` stores a telemetry file (CSV, JSON lines, a ROS 2 bag's ``.db3`` or
``.mcap``) as a drive of the plan; ``wits drive list PLAN_ID`` lists them; ``wits drive compare PLAN_ID
DRIVE_ID`` prints its residuals against the plan (design.md §11.4). The server is ``--url`` (or
``WITS_URL``), the token ``--token`` (or ``WITS_TOKEN``). Exit codes: 0 done; 3 bad input (the server's
message, and every bad row of a refused file, go to stderr); 4 the server could not be reached or failed.
"""
from __future__ import annotations

import json
import os
import sys

EXIT_OK, EXIT_BAD_INPUT, EXIT_UNAVAILABLE = 0, 3, 4
DEFAULT_URL = "http://127.0.0.1:8000"


def add_parser(sub) -> None:
    """Register ``wits drive import|list`` on the ``wits`` command's subparsers."""
    drive = sub.add_parser("drive", help="import and list a plan's executed drives (telemetry) on a wits server")
    actions = drive.add_subparsers(dest="action", required=True)
    imp = actions.add_parser("import", help="store a telemetry file (CSV, JSON lines, ROS 2 bag) as a drive of a plan")
    imp.add_argument("plan_id", type=int)
    imp.add_argument("file")
    imp.add_argument("--name", help="the drive's name (default: the file's name)")
    imp.add_argument("--sol", type=int, help="the sol it was driven on")
    imp.add_argument("--source", help="what produced it (e.g. rover, field test)")
    imp.add_argument("--format", choices=("csv", "jsonl", "rosbag2"), help="default: from the file's ending")
    imp.add_argument("--odometry-topic", help="a bag's nav_msgs/Odometry topic (default /odom)")
    imp.add_argument("--joint-topic", help="a bag's sensor_msgs/JointState topic (default /joint_states; '' for none)")
    imp.add_argument("--joint-map", action="append", metavar="NAME=[-]COLUMN",
                     help="a joint of the bag and the column it fills, '-' if it turns the other way (repeat it); "
                          "given, it replaces the default map (docs/telemetry.md)")
    listing = actions.add_parser("list", help="the plan's drives, oldest first")
    listing.add_argument("plan_id", type=int)
    listing.add_argument("--json", action="store_true", help="print JSON instead of a table")
    compare = actions.add_parser("compare", help="a drive's residuals against its plan: RMS, maximum, final error")
    compare.add_argument("plan_id", type=int)
    compare.add_argument("drive_id", type=int)
    compare.add_argument("--json", action="store_true", help="print the whole comparison (with its columns) as JSON")
    for p in (imp, listing, compare):
        p.add_argument("--url", default=os.environ.get("WITS_URL", DEFAULT_URL),
                       help="the wits server (default WITS_URL or %(default)s)")
        p.add_argument("--token", default=os.environ.get("WITS_TOKEN"), help="API token (default WITS_TOKEN)")
        p.set_defaults(handler=run)


def run(args) -> int:
    from .client import Client
    from .errors import ConnectionFailed, ImportRowsError, ServerError, WitsError

    try:
        with Client(args.url, args.token, timeout=300) as client:
            return {"import": _import, "list": _list, "compare": _compare}[args.action](client, args)
    except (ConnectionFailed, ServerError) as exc:
        print(f"wits: {exc}", file=sys.stderr)
        return EXIT_UNAVAILABLE
    except WitsError as exc:
        print(f"wits: {exc}", file=sys.stderr)
        for row in exc.rows if isinstance(exc, ImportRowsError) else ():
            column = f" ({row['field']})" if row.get("field") else ""
            print(f"  line {row.get('line')}{column}: {row['message']}", file=sys.stderr)
        return EXIT_BAD_INPUT


def _import(client, args) -> int:
    drive = client.import_drive(args.plan_id, args.file, name=args.name, sol=args.sol, source=args.source,
                                format=args.format, odometry_topic=args.odometry_topic, joint_topic=args.joint_topic,
                                joint_map=",".join(args.joint_map) if args.joint_map else None)
    print(f"stored drive {drive.id} '{drive.name}' of plan {drive.plan_id}: {drive.samples:,} samples, "
          f"{drive.duration_s:.1f} s, {drive.distance_m:.2f} m, ending at ({drive.end.x:.3f}, {drive.end.y:.3f}) "
          f"heading {drive.end.heading_deg:.1f}°")
    return EXIT_OK


def _list(client, args) -> int:
    drives = client.drives(args.plan_id)
    if args.json:
        print(json.dumps([d.model_dump(mode="json") for d in drives], indent=1))
        return EXIT_OK
    print(f"{'id':>5}  {'sol':>5}  {'samples':>8}  {'duration_s':>10}  {'distance_m':>10}  {'by':<12} {'at':<20} name")
    for d in drives:
        sol = "" if d.sol is None else d.sol
        print(f"{d.id:>5}  {sol:>5}  {d.samples:>8}  {d.duration_s:>10.1f}  {d.distance_m:>10.2f}  "
              f"{d.created_by:<12} {d.created_at.strftime('%Y-%m-%d %H:%M:%S'):<20} {d.name}")
    return EXIT_OK


def _compare(client, args) -> int:
    c = client.compare_drive(args.plan_id, args.drive_id)
    if args.json:
        print(c.model_dump_json(indent=1))
        return EXIT_OK
    print(f"drive {c.drive_id} of plan {c.plan_id} against revision {c.plan_revision}: "
          f"{c.distance_m:.2f} m driven of {c.planned_distance_m:.2f} m planned")
    print(f"  {'residual':<18} {'rms':>9} {'max':>9}  samples")
    for name, st in c.summary.items():
        unit = "m" if name.endswith("_m") else "deg"
        if st.samples:
            print(f"  {name:<18} {st.rms:>9.3f} {st.max_abs:>9.3f}  {st.samples}  ({unit})")
        else:
            print(f"  {name:<18} {'-':>9} {'-':>9}  0  (not in the telemetry)")
    f = c.final
    print(f"  final position error {f.position_error_m:.3f} m: along {f.along_m:+.3f} m, cross {f.cross_m:+.3f} m, "
          f"heading {f.heading_deg:+.2f} deg")
    return EXIT_OK
