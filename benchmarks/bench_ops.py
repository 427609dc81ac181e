"""Server CPU per operation (`make bench`): each request type alone, back to back from one client, against
one `wits serve` process on a throw-away PostgreSQL (and on SQLite), with the server process's own CPU
time (user + system, from /proc) divided by the number of requests.

The operations are the ones of the load benchmark's mix, one request each: open a plan (`GET …/state`),
read the plan, its hazards, its cached simulation, add a hazard, set the waypoints, and a stateless
`POST /api/simulate` of a short route. Baseline of the same run: `GET /api/health` (no authentication,
no database): what any request costs the server at least (HTTP parsing, routing, middleware).

WITS_OPS_REQUESTS (default 300) requests per operation; medians of wall time are printed beside.
"""
from __future__ import annotations

import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from pg import Cluster  # noqa: E402
from server import Server  # noqa: E402

REQUESTS = int(os.environ.get("WITS_OPS_REQUESTS", "300"))
ROUTE = [{"x": 10, "y": 12}, {"x": 38, "y": 25}, {"x": 62, "y": 48}, {"x": 88, "y": 62}]


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def seed(c) -> dict:
    """A plan on the default terrain with the load benchmark's shape: a ~90 m route and 20 hazards."""
    tid = c.get("/api/plans").json()[0]["terrain_id"]
    plan = c.post("/api/plans", json={"name": "ops", "terrain_id": tid}).json()
    for i in range(20):
        c.post(f"/api/plans/{plan['id']}/hazards", json={"x": 5 + 4.5 * i, "y": 30 + 3 * (i % 5), "radius": 0.8,
                                                         "comment": "seeded"}).raise_for_status()
    c.put(f"/api/plans/{plan['id']}/waypoints", json={"waypoints": ROUTE}, headers={"If-Match": '"21"'})
    return {"plan": plan["id"], "terrain": tid}


def operations(ids: dict) -> dict:
    pid = ids["plan"]
    state = {"revision": 22, "k": 0}

    def add_hazard(c):
        r = c.post(f"/api/plans/{pid}/hazards", json={"x": 50, "y": 80, "radius": 0.5, "comment": "op"},
                   headers={"If-Match": f'"{state["revision"]}"'})
        state["revision"] = r.json()["revision"]
        return r

    def set_waypoints(c):
        state["k"] += 1
        route = [ROUTE[0], {"x": 38 + state["k"] % 3, "y": 25}, *ROUTE[2:]]
        r = c.put(f"/api/plans/{pid}/waypoints", json={"waypoints": route}, headers={"If-Match": f'"{state["revision"]}"'})
        state["revision"] = r.json()["revision"]
        return r

    return {
        "GET /api/health (baseline)": lambda c: c.get("/api/health"),
        "GET plan": lambda c: c.get(f"/api/plans/{pid}"),
        "open plan (GET …/state)": lambda c: c.get(f"/api/plans/{pid}/state"),
        "GET hazards": lambda c: c.get(f"/api/plans/{pid}/hazards"),
        "GET simulation (cached)": lambda c: c.get(f"/api/plans/{pid}/simulation"),
        "POST hazard": add_hazard,
        "PUT waypoints": set_waypoints,
        "POST /api/simulate (90 m)": lambda c: c.post("/api/simulate", json={"terrain_id": ids["terrain"],
                                                                             "waypoints": ROUTE, "step": 0.1}),
    }


def measure(server: Server, label: str) -> None:
    with server.client() as c:
        ids = seed(c)
        ops = operations(ids)
        for op in ops.values():  # warm: terrain cache, compiled kernels, the state's simulation
            op(c).raise_for_status()
        print(f"{label}: {REQUESTS} requests per operation, one client, server CPU per request "
              f"(user + system) and the median wall time")
        base = None
        for name, op in ops.items():
            if name.startswith("GET simulation") or name.startswith("open plan"):
                c.get(f"/api/plans/{ids['plan']}/simulation").raise_for_status()  # cached: the writes moved on
            walls = []
            cpu0 = cpu_seconds(server.proc.pid)
            for _ in range(REQUESTS):
                t0 = time.perf_counter()
                op(c).raise_for_status()
                walls.append(time.perf_counter() - t0)
            cpu_ms = (cpu_seconds(server.proc.pid) - cpu0) / REQUESTS * 1e3
            base = cpu_ms if base is None else base
            ratio = "" if cpu_ms is base else f"  ({cpu_ms / base:4.1f}x the baseline)"
            print(f"  {name:<28} {cpu_ms:6.2f} ms CPU   wall median {statistics.median(walls) * 1e3:6.2f} ms{ratio}")


def main() -> int:
    cluster = Cluster()
    data = tempfile.mkdtemp(prefix="wits-ops-")
    servers = []
    try:
        for name in ("pg", "sqlite"):
            (Path(data) / name).mkdir()
        servers.append(Server(Path(data) / "pg", database_url=cluster.new_database()))
        measure(servers[-1], "PostgreSQL")
        servers.append(Server(Path(data) / "sqlite"))
        measure(servers[-1], "SQLite")
    finally:
        for s in servers:
            s.stop()
        cluster.stop()
        shutil.rmtree(data, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
