"""The first minute of a new install (issue 24): on an empty numba cache the server says ``starting``
until its solvers are compiled, and the first requests after ``ok`` do not wait for the compiler.

The cache is made cold for the server alone (``NUMBA_CACHE_DIR``, a fresh folder): the compile it then
does is the point of the test, a minute of one core.
"""
import time

import httpx

from server import TLS, Server

COMPILE_S = 600  # a cold compile on a loaded two-core machine: a minute or two; the bound is far above it


def test_a_server_on_a_cold_cache_is_starting_until_its_first_requests_are_fast(tmp_path):
    cache = tmp_path / "numba-cache"
    cache.mkdir()
    server = Server(tmp_path, wait=False, NUMBA_CACHE_DIR=str(cache))
    try:
        seen = []
        deadline = time.monotonic() + COMPILE_S
        while time.monotonic() < deadline:
            try:
                r = httpx.get(server.url + "/api/health", timeout=5, verify=TLS)
            except httpx.HTTPError:
                time.sleep(0.2)
                continue
            seen.append((r.status_code, r.json()["status"]))
            if r.status_code == 200:
                break
            assert r.headers["retry-after"] == "1"
            time.sleep(0.5)
        assert seen and seen[-1] == (200, "ok"), seen
        assert (503, "starting") in seen, "the server said ok before its solvers were ready"
        server.wait()
        with server.client() as admin:
            terrain = admin.post("/api/terrains/synthetic", json={"seed": 11, "size_m": 40, "cell_size": 0.2}).json()
            started = time.perf_counter()
            r = admin.post(f"/api/terrains/{terrain['id']}/height", json={"x": [3.0, 4.5], "y": [5.0, 6.5]})
            height_s = time.perf_counter() - started
            assert r.status_code == 200, r.text
            body = {"terrain_id": terrain["id"], "rover": "m2020", "waypoints": [{"x": 5, "y": 5}, {"x": 30, "y": 20}],
                    "hazards": [{"x": 15, "y": 12, "radius": 1.0}], "step": 0.1, "mode": "exact"}
            started = time.perf_counter()
            r = admin.post("/api/simulate", json=body)
            simulate_s = time.perf_counter() - started
            assert r.status_code == 200, r.text
        # Compiling either took 15-22 s; loaded, they take milliseconds. 5 s leaves room for a busy machine.
        assert height_s < 5 and simulate_s < 5, (height_s, simulate_s)
        print(f"first height query {height_s:.3f} s, first simulate {simulate_s:.3f} s after ready")
    finally:
        server.stop()
