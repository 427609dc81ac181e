"""A burst of requests larger than the database pool is served, not stalled.

Before api/gate.py, 150 requests at once held every pooled connection between their thread-pool steps
while newer requests' threads waited for a connection: the process stood still until the pool's 30 s
timeout and then answered 500 (found by benchmarks/bench_load.py).
"""
import asyncio
import time

import httpx

from server import Server


async def burst(server, paths, headers):
    limits = httpx.Limits(max_connections=len(paths), max_keepalive_connections=0)
    async with httpx.AsyncClient(base_url=server.url, headers=headers, timeout=120, limits=limits) as client:
        return await asyncio.gather(*(client.get(p) for p in paths), return_exceptions=True)


def test_150_simultaneous_requests_on_postgresql_all_succeed_quickly(postgres, tmp_path):
    server = Server(tmp_path, database_url=postgres.new_database())
    try:
        with server.client() as c:
            pid = c.get("/api/plans").json()[0]["id"]
        paths = [f"/api/plans/{pid}/{what}" for what in ("hazards", "waypoints", "members") for _ in range(50)]
        t0 = time.monotonic()
        answers = asyncio.run(burst(server, paths, {"Authorization": f"Bearer {server.token}"}))
        elapsed = time.monotonic() - t0
        statuses = [a.status_code if isinstance(a, httpx.Response) else type(a).__name__ for a in answers]
        assert statuses == [200] * len(paths)
        assert elapsed < 20, f"{elapsed:.1f} s: the pool stalled"  # a stall lasts the pool's 30 s timeout
        with server.client() as c:  # and the process still serves
            assert c.get(f"/api/plans/{pid}").status_code == 200
    finally:
        server.stop()
