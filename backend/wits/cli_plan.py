"""``wits plan export|import|approve|send``: plan files to and from a running wits server, and a plan's
approval and sending (docs/approval.md).

The server is ``--url`` (or ``WITS_URL``, default http://127.0.0.1:8000), the
API token ``--token`` (or ``WITS_TOKEN``). Exit codes: 0 done; 3 bad input (a
file that cannot be read, or a request the server refused with a 4xx: its
message, and every bad row of a refused file, go to stderr); 4 the server
could not be reached or failed (5xx).
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

EXIT_OK, EXIT_BAD_INPUT, EXIT_UNAVAILABLE = 0, 3, 4
DEFAULT_URL = "http://127.0.0.1:8000"
FORMATS = ("plan.json", "hazards.geojson", "hazards.csv", "waypoints.geojson", "waypoints.csv", "poses.csv",
           "path.geojson", "path.kml")


def add_parser(sub) -> None:
    """Register ``wits plan export|import`` on the ``wits`` command's subparsers."""
    plan = sub.add_parser("plan", help="export, import, approve and send plans through a wits server")
    actions = plan.add_subparsers(dest="action", required=True)
    export = actions.add_parser("export", help="download a plan as a file (plan.json, GeoJSON, CSV, KML)")
    export.add_argument("plan_id", type=int)
    export.add_argument("--format", default="plan.json", choices=FORMATS, help="which file (default plan.json)")
    export.add_argument("-o", "--output", help="file to write (default: standard output)")
    imp = actions.add_parser("import", help="create a new plan from a plan.json file, on the terrain it names")
    imp.add_argument("file")
    approve = actions.add_parser("approve", help="approve a revision of a plan (planner; docs/approval.md)")
    send = actions.add_parser("send", help="send an approved revision to the rover as a drive job (planner)")
    for p in (approve, send):
        p.add_argument("plan_id", type=int)
        p.add_argument("--revision", type=int, required=True, help="the revision: the plan's current one")
    for p in (export, imp, approve, send):
        p.add_argument("--url", default=os.environ.get("WITS_URL", DEFAULT_URL),
                       help="the wits server (default WITS_URL or %(default)s)")
        p.add_argument("--token", default=os.environ.get("WITS_TOKEN"), help="API token (default WITS_TOKEN)")
        p.set_defaults(handler=run)
    add_sequence(actions)


def run(args) -> int:
    import httpx

    headers = {"Authorization": f"Bearer {args.token}"} if args.token else {}
    try:
        with httpx.Client(base_url=args.url.rstrip("/"), headers=headers, timeout=120) as client:
            action = {"export": _export, "import": _import, "approve": _status, "send": _status,
                      "sequence": _sequence}[args.action]
            return action(client, args)
    except httpx.HTTPError as exc:
        print(f"wits: cannot reach the server at {args.url}: {exc}", file=sys.stderr)
        return EXIT_UNAVAILABLE


def _refused(response) -> int:
    """Print the server's error (and every bad row); the exit code for it."""
    try:
        error = response.json()["error"]
    except (ValueError, KeyError, TypeError):
        error = {"message": f"HTTP {response.status_code}: {response.text[:500]}"}
    field = f"{error['field']}: " if error.get("field") else ""
    print(f"wits: {field}{error.get('message')}", file=sys.stderr)
    for row in error.get("rows") or []:
        where = f"line {row['line']}" if row.get("line") else "file"
        column = f" ({row['field']})" if row.get("field") else ""
        print(f"  {where}{column}: {row['message']}", file=sys.stderr)
    return EXIT_BAD_INPUT if 400 <= response.status_code < 500 else EXIT_UNAVAILABLE


def _export(client, args) -> int:
    response = client.get(f"/api/plans/{args.plan_id}/export/{args.format}")
    return _written(response, args, f"{args.format} of plan {args.plan_id}")


def _written(response, args, what: str) -> int:
    """A downloaded file to ``--output`` (or standard output), or the server's refusal."""
    if response.status_code != 200:
        return _refused(response)
    if not args.output or args.output == "-":
        sys.stdout.buffer.write(response.content)
        return EXIT_OK
    try:
        Path(args.output).write_bytes(response.content)
    except OSError as exc:
        print(f"wits: cannot write {args.output}: {exc.strerror}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(f"wrote {args.output} ({what}, {len(response.content):,} bytes)", file=sys.stderr)
    return EXIT_OK


def _import(client, args) -> int:
    try:
        data = Path(args.file).read_bytes()
    except OSError as exc:
        print(f"wits: cannot read {args.file}: {exc.strerror}", file=sys.stderr)
        return EXIT_BAD_INPUT
    response = client.post("/api/plans/import", content=data, headers={"Content-Type": "application/json"})
    if response.status_code != 201:
        return _refused(response)
    plan = response.json()
    print(f"imported {args.file} as plan {plan['id']} ({plan['name']!r} on terrain {plan['terrain_id']})",
          file=sys.stderr)
    print(plan["id"])
    return EXIT_OK


def _status(client, args) -> int:
    """``approve``: the approved status; ``send``: the drive job's id on standard output."""
    path = "approval" if args.action == "approve" else "send"
    response = client.post(f"/api/plans/{args.plan_id}/{path}", json={"revision": args.revision})
    if response.status_code not in (200, 202):
        return _refused(response)
    body = response.json()
    if args.action == "approve":
        print(f"plan {args.plan_id}: revision {body['approved_revision']} approved by {body['approved_by']}",
              file=sys.stderr)
        return EXIT_OK
    print(f"plan {args.plan_id}: revision {body['status']['sent_revision']} sent as drive job {body['job']['id']}",
          file=sys.stderr)
    print(body["job"]["id"])
    return EXIT_OK


def add_sequence(actions) -> None:
    """``wits plan sequence PLAN_ID [--format json|ros_path|nav2] [-o FILE]`` (docs/commands.md)."""
    seq = actions.add_parser("sequence", help="download a plan's command sequence (JSON, a ROS 2 nav_msgs/Path "
                                              "or a nav2 waypoint list, as YAML)")
    seq.add_argument("plan_id", type=int)
    seq.add_argument("--format", default="json", choices=("json", "ros_path", "nav2"), help="default json")
    seq.add_argument("-o", "--output", help="file to write (default: standard output)")
    seq.add_argument("--url", default=os.environ.get("WITS_URL", DEFAULT_URL),
                     help="the wits server (default WITS_URL or %(default)s)")
    seq.add_argument("--token", default=os.environ.get("WITS_TOKEN"), help="API token (default WITS_TOKEN)")
    seq.set_defaults(handler=run)


def _sequence(client, args) -> int:
    response = client.get(f"/api/plans/{args.plan_id}/sequence", params={"format": args.format})
    return _written(response, args, f"{args.format} sequence of plan {args.plan_id}")
