"""A terrain's preparation is a job (docs/design.md §8.7): registering or uploading a terrain answers its
``job_id``; the job shows progress, can be cancelled (the terrain then shows failed) and run again,
is queued whatever the per-user limit but counts towards it, stops at the time cap,
and a terrain recorded before preparations were jobs gets one at the next start.

SQLite with the server's own runner, and PostgreSQL as docker-compose runs it: a web server that runs no
jobs (``WITS_JOB_RUNNER=0``) and a separate ``wits worker`` process.
"""
import os
import sqlite3
import time
from pathlib import Path

import numpy as np
import pytest
import rasterio
from rasterio.transform import from_origin

import forkserver
from server import Server, poll, user_on
from utm_dem import write_utm_dem

ENDED = ("done", "failed", "cancelled")


def write_big_dem(path, n=6000) -> str:
    """An ``n`` x ``n`` GeoTIFF (36 M cells at 6000: a preparation of several seconds here, 12 s of CPU
    under load; 16 M at 4000: 5.8 s of CPU in 9 steps)."""
    y = np.linspace(0, 40, n, dtype=np.float32)
    z = (np.sin(y)[:, None] * np.cos(y)[None, :] * 5).astype("float32")
    with rasterio.open(path, "w", driver="GTiff", width=n, height=n, count=1, dtype="float32", crs="EPSG:32611",
                       transform=from_origin(400_000, 4_000_000, 1.0, 1.0), tiled=True, blockxsize=512,
                       blockysize=512) as ds:
        ds.write(z, 1)
    return str(path)


@pytest.fixture(scope="module")
def roots(tmp_path_factory):
    folder = tmp_path_factory.mktemp("prep-roots")
    write_utm_dem(folder / "small.tif")
    write_big_dem(folder / "big.tif")  # over the time cap of 2 s on any machine
    write_big_dem(folder / "mid.tif", 4000)  # long enough to be cancelled mid-way, and then prepared whole
    return folder


class Worker:
    """``wits worker`` in a child process, on the server's database and data directory."""

    def __init__(self, data, url):
        env = {**os.environ, "WITS_DATA_DIR": str(data), "WITS_DATABASE_URL": url,
               "WITS_WORKER_ALIVE_FILE": str(Path(data) / "worker.alive")}
        self.log = open(Path(data) / "worker.log", "wb")
        self.proc = forkserver.start(["worker"], env, self.log)

    def stop(self):
        self.proc.terminate()
        self.proc.wait(20)
        self.log.close()


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def setup(request, tmp_path_factory, roots):
    data = tmp_path_factory.mktemp("prep-jobs")
    env = {"WITS_TERRAIN_ROOTS": str(roots), "WITS_JOBS_PER_USER": "1", "WITS_JOB_STALE_S": "6", "WITS_DEMO_PLAN": "0"}
    if request.param == "postgresql":
        url = request.getfixturevalue("postgres").new_database()
        server = Server(data, database_url=url, WITS_JOB_RUNNER="0", **env)
        worker = Worker(data, url)
    else:
        server, worker = Server(data, **env), None
    yield request.param, server, data
    if worker:
        worker.stop()
    server.stop()


@pytest.fixture(scope="module")
def admin(setup):
    with setup[1].client() as c:
        yield c


def until(client, path, done, timeout=180.0):
    return poll(client, path, done, timeout)


def register(client, name, dem):
    r = client.post("/api/terrains/register", json={"name": name, "dem": dem})
    assert r.status_code == 202, r.text
    return r.json()


def test_a_registration_answers_its_job_which_prepares_the_terrain(admin, roots):
    terrain = register(admin, "prep small", str(roots / "small.tif"))
    assert terrain["status"] == "preparing" and isinstance(terrain["job_id"], int)
    job = until(admin, f"/api/jobs/{terrain['job_id']}", lambda j: j["state"] in ENDED)
    assert job["state"] == "done" and job["kind"] == "prepare_terrain", job
    assert job["result_url"] == f"/api/terrains/{terrain['id']}" and job["progress"] == 1
    ready = admin.get(job["result_url"]).json()
    assert ready["status"] == "ready" and ready["tiles"] is not None and ready["job_id"] == job["id"]
    again = admin.post("/api/jobs", json={"kind": "prepare_terrain", "terrain_id": terrain["id"]})
    assert again.status_code == 409 and again.json()["error"]["field"] == "terrain_id", again.text


def test_a_cancelled_preparation_shows_failed_and_can_be_run_again(admin, roots):
    terrain = register(admin, "prep big", str(roots / "mid.tif"))
    path = f"/api/jobs/{terrain['job_id']}"
    running = until(admin, path, lambda j: j["state"] == "running" and j["progress"] > 0)
    assert running["state"] == "running", running
    assert admin.delete(path).json()["cancel_requested"]
    cancelled = until(admin, path, lambda j: j["state"] in ENDED)
    assert cancelled["state"] == "cancelled" and cancelled["result"] is None, cancelled
    shown = admin.get(f"/api/terrains/{terrain['id']}").json()
    assert shown["status"] == "failed" and "cancelled" in shown["error"] and shown["tiles"] is None, shown

    restarted = admin.post("/api/jobs", json={"kind": "prepare_terrain", "terrain_id": terrain["id"]})
    assert restarted.status_code == 202, restarted.text
    assert admin.get(f"/api/terrains/{terrain['id']}").json()["status"] == "preparing"
    job = until(admin, f"/api/jobs/{restarted.json()['id']}", lambda j: j["state"] in ENDED)
    assert job["state"] == "done", job
    ready = admin.get(f"/api/terrains/{terrain['id']}").json()
    assert ready["status"] == "ready" and ready["error"] is None and ready["job_id"] == job["id"]


def test_an_upload_is_queued_whatever_the_limit_and_counts_towards_it(admin, setup, roots):
    """An upload's preparation is never refused (the file is here already), but it is one of the
    uploader's jobs: with it queued, the next job they start is 429."""
    server = setup[1]
    user_on(admin, "prep-pam", "planner", "a long enough password")
    token = admin.post("/api/users/prep-pam/tokens", json={"name": "t"}).json()["token"]
    with server.client(token=token) as pam:
        busy = pam.post("/api/jobs", json={"kind": "synthetic_terrain", "size_m": 400, "cell_size": 0.5})
        assert busy.status_code == 202, busy.text  # the one job the limit (1) allows
        with open(roots / "small.tif", "rb") as f:
            r = pam.post("/api/terrains", data={"name": "prep queued"}, files={"dem": ("small.tif", f)})
        assert r.status_code == 201 and r.json()["job_id"] is not None, r.text
        refused = pam.post("/api/jobs", json={"kind": "synthetic_terrain", "size_m": 20, "cell_size": 0.5})
        assert refused.status_code == 429 and refused.json()["error"]["code"] == "rate_limited", refused.text
        pam.delete(f"/api/jobs/{busy.json()['id']}")
        job = until(pam, f"/api/jobs/{r.json()['job_id']}", lambda j: j["state"] in ENDED)
        assert job["state"] == "done", job
        assert pam.get(f"/api/terrains/{r.json()['id']}").json()["status"] == "ready"


def test_a_job_over_the_time_cap_fails_saying_so_and_old_records_get_a_job_at_start(tmp_path, roots):
    server = Server(tmp_path, WITS_TERRAIN_ROOTS=str(roots), WITS_JOB_MAX_S="2", WITS_DEMO_PLAN="0")
    try:
        with server.client() as c:
            terrain = register(c, "prep capped", str(roots / "big.tif"))
            job = until(c, f"/api/jobs/{terrain['job_id']}", lambda j: j["state"] in ENDED)
            assert job["state"] == "failed" and "WITS_JOB_MAX_S" in job["error"], job
            shown = c.get(f"/api/terrains/{terrain['id']}").json()
            assert shown["status"] == "failed" and "WITS_JOB_MAX_S" in shown["error"]
            small = register(c, "prep old", str(roots / "small.tif"))
            until(c, f"/api/jobs/{small['job_id']}", lambda j: j["state"] in ENDED)
        server.proc.terminate()
        server.proc.wait(15)
        # As a record of before jobs prepared terrains: preparing, and no job names it.
        with sqlite3.connect(tmp_path / "wits.db") as con:
            con.execute("UPDATE terrains SET status = 'preparing', progress = 0 WHERE id = ?", (small["id"],))
            con.execute("DELETE FROM jobs WHERE terrain_id = ?", (small["id"],))
        server._spawn()
        server.wait()
        with server.client() as c:
            ready = until(c, f"/api/terrains/{small['id']}", lambda t: t["status"] != "preparing")
            assert ready["status"] == "ready" and ready["job_id"] is not None, ready
            job = c.get(f"/api/jobs/{ready['job_id']}").json()  # made at this start (SQLite may reuse the id)
            assert job["kind"] == "prepare_terrain" and job["state"] == "done" and job["attempts"] == 1, job
    finally:
        server.stop()
