"""Service benchmark (`make bench`): latency of POST /api/simulate for a 200 m path at 5 cm step,
and of a hazard edit round trip (write through one client, event received by another), against a
real server on loopback. Medians and p95 over repeated requests; baseline: the same simulation
through the library in this process.
"""
from __future__ import annotations

import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import wits  # noqa: E402
from server import Server  # noqa: E402
from websockets.sync.client import connect  # noqa: E402


def pct(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


def bench_columns(server, c, tid):
    """A 10^5-sample plan read by wits.Client: its columns as an Arrow stream against the JSON answer
    (baseline), both cached on the server, decoded into the same numpy columns."""
    plan = c.post("/api/plans", json={"name": "columns", "terrain_id": tid,
                                      "settings": {"step": 0.01}}).json()
    zigzag = [{"x": 5 + 90 * (i % 2), "y": 5 + 9 * i} for i in range(11)]  # ~1 km at 1 cm: ~10^5 samples
    c.put(f"/api/plans/{plan['id']}/waypoints", json={"waypoints": zigzag}, headers={"If-Match": '"1"'})
    with wits.Client(server.url, server.token) as client:
        sim = client.simulation(plan["id"])  # computed and cached (both forms made on first use)
        plain = wits.client.Simulation.from_json
        forms = {"Arrow": lambda: client.simulation(plan["id"]),
                 "JSON (baseline)": lambda: plain(client._t.json("GET", f"/api/plans/{plan['id']}/simulation"))}
        times = {}
        for name, read in forms.items():
            read()
            runs = []
            for _ in range(7):
                t0 = time.perf_counter()
                read()
                runs.append(time.perf_counter() - t0)
            times[name] = statistics.median(runs)
    print(f"wits.Client reads a {len(sim.samples):,}-sample simulation (cached, gzip): Arrow "
          f"{times['Arrow'] * 1e3:.0f} ms, JSON {times['JSON (baseline)'] * 1e3:.0f} ms (median of 7) -> "
          f"{times['JSON (baseline)'] / times['Arrow']:.1f}x faster")


def main():
    with tempfile.TemporaryDirectory() as data:
        server = Server(data)
        try:
            with server.client() as c:
                plan = c.get("/api/plans").json()[0]
                tid, pid = plan["terrain_id"], plan["id"]
                # A 200 m route across the default 100 m terrain: 4,000 samples at 5 cm.
                waypoints = [{"x": 5, "y": 5}, {"x": 95, "y": 45}, {"x": 5, "y": 60}, {"x": 5, "y": 70.27}]
                hazards = [{"x": 10 + 8 * i, "y": 20 + 6 * (i % 7), "radius": 1.0} for i in range(10)]
                body = {"terrain_id": tid, "waypoints": waypoints, "hazards": hazards, "step": 0.05}
                c.post("/api/simulate", json=body)  # warm: terrain load, compile
                times = []
                for _ in range(30):
                    t0 = time.perf_counter()
                    r = c.post("/api/simulate", json=body)
                    times.append(time.perf_counter() - t0)
                samples = len(r.json()["samples"]["s"])
                terrain = wits.Terrain.synthetic(seed=1, size_m=100, cell_size=0.1)
                lib = []
                for _ in range(30):
                    t0 = time.perf_counter()
                    wits.simulate(terrain, "m2020", [(w["x"], w["y"]) for w in waypoints],
                                  [wits.Hazard(**h) for h in hazards], step=0.05)
                    lib.append(time.perf_counter() - t0)
                print(f"POST /api/simulate, {r.json()['summary']['length_m']:.0f} m at 5 cm ({samples:,} samples): "
                      f"median {statistics.median(times) * 1e3:.1f} ms, p95 {pct(times, 0.95) * 1e3:.1f} ms")
                print(f"  baseline wits.simulate in process: median {statistics.median(lib) * 1e3:.1f} ms "
                      f"(HTTP + JSON add {(statistics.median(times) - statistics.median(lib)) * 1e3:.1f} ms)")
                url = server.url.replace("http", "ws") + f"/api/plans/{pid}/events"
                with connect(url, additional_headers={"Authorization": f"Bearer {server.token}"}) as ws:
                    trips = []
                    for i in range(30):
                        t0 = time.perf_counter()
                        c.post(f"/api/plans/{pid}/hazards", json={"x": 50, "y": 50, "radius": 1, "comment": str(i)})
                        while json.loads(ws.recv(timeout=5))["payload"].get("hazard", {}).get("comment") != str(i):
                            pass
                        trips.append(time.perf_counter() - t0)
                print(f"hazard edit round trip (write -> event at a second client): "
                      f"median {statistics.median(trips) * 1e3:.1f} ms, p95 {pct(trips, 0.95) * 1e3:.1f} ms")
                bench_columns(server, c, tid)
        finally:
            server.stop()


if __name__ == "__main__":
    main()
