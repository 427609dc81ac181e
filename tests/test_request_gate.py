"""Serving under load: a burst of requests larger than the database pool is served, not stalled; an idle
keep-alive connection outlives the clients' own idle limit.

Before api/gate.py, 150 requests at once held every pooled connection between their thread-pool steps
while newer requests' threads waited for a connection: the process stood still until the pool's 30 s
timeout and then answered 500 (found by benchmarks/bench_load.py).
"""
import asyncio
import http.client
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


def test_an_idle_keep_alive_connection_is_still_open_after_6_s(tmp_path):
    """httpx drops idle connections after 5 s; a server dropping them at 5 s too races it, and a request
    sent at that moment fails with 'Server disconnected' (seen twice in a 60 s load run)."""
    server = Server(tmp_path)
    try:
        conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=10)
        conn.request("GET", "/api/health")
        assert conn.getresponse().read() and conn.sock is not None
        first = conn.sock
        time.sleep(6)
        conn.request("GET", "/api/health")  # on the same socket: raises RemoteDisconnected if it was closed
        assert conn.getresponse().status == 200 and conn.sock is first
        conn.close()
    finally:
        server.stop()
