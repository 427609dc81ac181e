"""Load benchmark (`make bench`): 50 simulated users for 60 s against two wits processes on one PostgreSQL.

A throw-away PostgreSQL cluster and two `wits serve` processes on it (loopback), a few plans on two
synthetic terrains with waypoints (~90 m routes) and hazards. Each user has its own account and API
token (made once by the admin: no password logins, so login rate limits play no part), works on one
plan through one of the two servers, keeps that plan's event stream open, and loops over open plan /
edit hazard / edit waypoints / simulate (loadgen.MIX) with a think time between actions. Per
operation: count, errors (non-2xx other than 409, and exceptions: must be 0), conflicts (409s, then
retried on the current revision), p50/p95/p99 of the whole operation (its requests, and any retries
after a conflict, until the write is acknowledged) and the p50 of its single HTTP requests. Events: every acknowledged
write must reach every stream on its plan; the lag is commit (server clock) to arrival (same host).
Baseline from the same run: the same mix by one user alone, back to back, for 10 s (p50).

WITS_LOAD_SECONDS (default 60), WITS_LOAD_USERS (50), WITS_LOAD_PLANS (5), WITS_LOAD_THINK_S (mean
pause between a user's actions, default 0.5), WITS_LOAD_BASIS (``version``, default: writes name the
version of what they change; ``revision``: the plan revision, the whole-plan rule of older clients). Exits 1 if any error or missing event was seen.
"""
from __future__ import annotations

import asyncio
import os
import random
import shutil
import ssl
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from loadgen import ARROW, BASIS, MIX, Stats, Target, User  # noqa: E402
from pg import Cluster  # noqa: E402
from server import Server  # noqa: E402

SECONDS = float(os.environ.get("WITS_LOAD_SECONDS", "60"))
USERS = int(os.environ.get("WITS_LOAD_USERS", "50"))
PLANS = int(os.environ.get("WITS_LOAD_PLANS", "5"))
THINK_S = float(os.environ.get("WITS_LOAD_THINK_S", "0.5"))
BASELINE_S = min(10.0, SECONDS)


def pct(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))] if values else float("nan")


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def seed(admin, plans: int) -> list[Target]:
    """Plans on two 100 m synthetic terrains, each with a ~90 m route and 20 hazards."""
    terrains = [admin.get("/api/plans").json()[0]["terrain_id"],
                admin.post("/api/terrains/synthetic", json={"name": "Synthetic Mars (seed 2)", "seed": 2}).json()["id"]]
    rng = random.Random(7)
    targets = []
    for p in range(plans):
        tid = terrains[p % 2]
        plan = admin.post("/api/plans", json={"name": f"load {p}", "terrain_id": tid}).json()
        route = [(10, 12 + 3 * p), (38, 25 + 3 * p), (62, 48 + 2 * p), (88, 62 + 2 * p)]
        admin.put(f"/api/plans/{plan['id']}/waypoints", json={"waypoints": [{"x": x, "y": y} for x, y in route]},
                  headers={"If-Match": f'"{plan["revision"]}"'}).raise_for_status()
        for _ in range(20):
            admin.post(f"/api/plans/{plan['id']}/hazards",
                       json={"x": rng.uniform(5, 95), "y": rng.uniform(5, 95), "radius": rng.uniform(0.3, 1.5),
                             "comment": "seeded"}).raise_for_status()
        targets.append(Target(plan["id"], tid, route))
    return targets


def accounts(admin, count: int) -> list[str]:
    tokens = []
    for i in range(count):
        name = f"scientist{i:02d}"
        admin.post("/api/users", json={"username": name, "password": f"load-test-{i:04d}", "role": "scientist"}
                   ).raise_for_status()
        tokens.append(admin.post(f"/api/users/{name}/tokens", json={"name": "load"}).json()["token"])
    return tokens


async def session(users: list[User], seconds: float, think_s: float) -> float:
    """Open every stream, run every user for ``seconds``, let the last events arrive; returns the wall time."""
    stop, opened = asyncio.Event(), [asyncio.Event() for _ in users]
    streams = [asyncio.create_task(u.stream(o, stop)) for u, o in zip(users, opened)]
    await asyncio.gather(*(o.wait() for o in opened))
    shared_tls = ssl.create_default_context()
    clients = [u.client(shared_tls) for u in users]  # before the clock: see User.client
    t0 = time.monotonic()
    await asyncio.gather(*(u.run(t0 + seconds, think_s, http=c) for u, c in zip(users, clients)))
    wall = time.monotonic() - t0
    await asyncio.sleep(2.0)  # events of the last writes still on their way
    stop.set()
    await asyncio.gather(*streams)
    return wall


def report(stats: Stats, base: Stats, users: list[User]) -> int:
    """Print the table; returns the number of errors and missing events."""
    print(f"{'operation':<16} {'count':>7} {'errors':>6} {'conflicts':>9} {'p50 ms':>8} {'p95 ms':>8} "
          f"{'p99 ms':>8} {'request p50':>11}   baseline p50 ms (1 user alone)")
    for op in MIX:
        t, b, r = stats.latencies[op], base.latencies[op], stats.request_latencies[op]
        print(f"{op:<16} {len(t):>7} {stats.errors[op]:>6} {stats.conflicts[op]:>9} {pct(t, .5) * 1e3:>8.1f} "
              f"{pct(t, .95) * 1e3:>8.1f} {pct(t, .99) * 1e3:>8.1f} {pct(r, .5) * 1e3:>11.1f}   "
              f"{pct(b, .5) * 1e3:8.1f}  (n={len(b)})")
    writes = {}
    for u in users:
        writes[u.target.plan_id] = writes.get(u.target.plan_id, 0) + u.acked
    expected = sum(writes[u.target.plan_id] for u in users)
    received = sum(u.events for u in users)
    lags = [lag for u in users for lag in u.event_lags]
    # A stream must see exactly the acknowledged writes of its plan: no fewer (lost), no more (phantom).
    wrong = [f"{u.name} {u.events}/{writes[u.target.plan_id]}" for u in users if u.events != writes[u.target.plan_id]]
    print(f"{'events':<16} {received:>7} {stats.errors['events'] + len(wrong):>6} {'':>9} {pct(lags, .5) * 1e3:>8.1f} "
          f"{pct(lags, .95) * 1e3:>8.1f} {pct(lags, .99) * 1e3:>8.1f} {'':>11}   commit -> stream; {expected} expected "
          f"(every acknowledged write at every stream of its plan){'; wrong: ' + ', '.join(wrong[:5]) if wrong else ''}")
    edits = [op for op in MIX if op.startswith("edit")]
    accepted, refused = sum(stats.acked[op] for op in edits), sum(stats.conflicts[op] for op in edits)
    per_op = ", ".join(f"{op} {stats.conflicts[op] / max(1, stats.acked[op]):.3f}" for op in edits)
    false = sum(stats.false_conflicts.values())
    print(f"conflicts per accepted edit ({BASIS} basis): {refused / max(1, accepted):.3f} ({refused} refused, "
          f"{accepted} accepted; {per_op}); false conflicts (not the same object): {false}")
    for line in stats.samples + [f"baseline {line}" for line in base.samples]:
        print("  error:", line)
    return sum(stats.errors.values()) + sum(base.errors.values()) + len(wrong) + false


async def burst(servers, tokens, targets) -> list[float]:
    """Every user opens its plan in the same instant, on a revision nobody has opened yet (each plan just
    changed): the worst start of a session, and the one the staggered session above does not have.
    Each user has its own client, made (and connected) before the clock starts."""
    import httpx

    clients = [httpx.AsyncClient(base_url=servers[i % 2].url, timeout=60,
                                 headers={"Authorization": f"Bearer {tokens[i]}", **ARROW}) for i in range(USERS)]
    try:
        await asyncio.gather(*(c.get("/api/health") for c in clients))  # connections open, as a browser's are

        async def one(i):
            t0 = time.perf_counter()
            (await clients[i].get(f"/api/plans/{targets[i % len(targets)].plan_id}/state")).raise_for_status()
            return time.perf_counter() - t0

        return list(await asyncio.gather(*(one(i) for i in range(USERS))))
    finally:
        await asyncio.gather(*(c.aclose() for c in clients))


def main() -> int:
    cluster = Cluster()
    servers = []
    data = tempfile.mkdtemp(prefix="wits-load-")
    try:
        url = cluster.new_database()
        servers = [Server(data, database_url=url) for _ in range(2)]
        with servers[0].client() as admin:
            targets = seed(admin, PLANS)
            tokens = accounts(admin, USERS + 1)
        for s in servers:  # warm each process: terrain caches, compiled kernels
            with s.client() as c:
                for t in targets[:2]:
                    c.get(f"/api/plans/{t.plan_id}/simulation").raise_for_status()
                    c.post("/api/simulate", json={"terrain_id": t.terrain_id, "waypoints": [
                        {"x": x, "y": y} for x, y in t.route]}).raise_for_status()

        print(f"bench_load: servers pid {servers[0].proc.pid} and {servers[1].proc.pid}; {BASELINE_S:.0f} s baseline, "
              f"then {USERS} users x {SECONDS:.0f} s", file=sys.stderr, flush=True)
        base = Stats()
        alone = User("baseline", servers[0].url, tokens[USERS], targets[0], base, seed=1000)
        asyncio.run(session([alone], BASELINE_S, 0.0))

        stats = Stats()
        users = [User(f"u{i:02d}", servers[i % 2].url, tokens[i], targets[i % len(targets)], stats, seed=i)
                 for i in range(USERS)]
        cpu0 = [cpu_seconds(s.proc.pid) for s in servers]
        me0 = time.process_time()
        wall = asyncio.run(session(users, SECONDS, THINK_S))
        cpu = [cpu_seconds(s.proc.pid) - c for s, c in zip(servers, cpu0)]
        print(f"load: {USERS} users x {wall:.0f} s (think 0-{2 * THINK_S:.1f} s), 2 wits processes on one "
              f"PostgreSQL, {len(targets)} plans, {os.cpu_count()} CPUs (load average {os.getloadavg()[0]:.1f}); "
              f"{stats.requests / wall:.0f} requests/s; "
              f"CPU: servers {cpu[0]:.0f} s + {cpu[1]:.0f} s, load generator {time.process_time() - me0:.0f} s")
        failed = report(stats, base, users)
        with servers[0].client() as admin:  # a new revision of every plan: nothing of it is cached yet
            for t in targets:
                admin.post(f"/api/plans/{t.plan_id}/hazards", json={"x": 50, "y": 50, "radius": 0.3, "comment": "burst",
                                                                    "revision": admin.get(f"/api/plans/{t.plan_id}")
                                                                    .json()["revision"]}).raise_for_status()
        times = asyncio.run(burst(servers, tokens, targets))
        print(f"burst: {USERS} users open their plans at once, each plan at a new revision: p50 "
              f"{pct(times, .5) * 1e3:.0f} ms, p95 {pct(times, .95) * 1e3:.0f} ms, max {max(times) * 1e3:.0f} ms "
              f"(baseline: open plan alone, p50 {pct(base.latencies['open plan'], .5) * 1e3:.0f} ms)")
        return 1 if failed else 0
    finally:
        for s in servers:
            s.stop()
        cluster.stop()
        shutil.rmtree(data, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
