"""Crash durability: SIGKILL the server mid-burst or mid-upload, restart it on the same data, check.

Every write acknowledged before the kill is there after the restart, the database passes its own
integrity check (SQLite ``PRAGMA integrity_check``; PostgreSQL amcheck over every table and B-tree
index), the change log and the stored plan agree, and a terrain whose upload was cut short is not
visible anywhere: no row, no file in the data directory.
"""
import json
import os
import signal
import sqlite3
import threading
import time

import httpx
import numpy as np
import pytest
from websockets.sync.client import connect

from plan_writes import Log, new_plan, stored, write
from server import Server

WRITERS = 3
KILL_AFTER = 45        # acknowledged writes before the kill


def kill(server: Server) -> None:
    os.kill(server.proc.pid, signal.SIGKILL)
    server.proc.wait(10)
    server.log.close()


def restart(server: Server, data_dir) -> Server:
    (data_dir / "server.log").rename(data_dir / f"killed-{time.monotonic_ns()}.log")
    return Server(data_dir, database_url=server.database_url, **server.extra_env)  # the same settings


def sqlite_checked(data_dir) -> dict:
    """``PRAGMA integrity_check`` and the foreign keys of the database file; returns row counts."""
    with sqlite3.connect(data_dir / "wits.db") as db:
        assert db.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        assert db.execute("PRAGMA foreign_key_check").fetchall() == []
        tables = [r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")]
        return {t: db.execute(f'SELECT count(*) FROM "{t}"').fetchone()[0] for t in tables}


def postgres_checked(url: str) -> dict:
    """amcheck: every heap (verify_heapam) and every B-tree index, with all heap tuples indexed."""
    import psycopg

    with psycopg.connect(url.replace("postgresql+psycopg", "postgresql"), autocommit=True) as db:
        db.execute("CREATE EXTENSION IF NOT EXISTS amcheck")
        tables = [r[0] for r in db.execute(
            "SELECT c.oid::regclass::text FROM pg_class c JOIN pg_namespace n ON n.oid = c.relnamespace "
            "WHERE n.nspname = 'public' AND c.relkind = 'r'")]
        counts = {}
        for table in tables:
            assert db.execute("SELECT * FROM verify_heapam(%s::regclass)", (table,)).fetchall() == [], table
            counts[table] = db.execute(f"SELECT count(*) FROM {table}").fetchone()[0]
        indexes = [r[0] for r in db.execute(
            "SELECT c.oid::regclass::text FROM pg_index i JOIN pg_class c ON c.oid = i.indexrelid "
            "JOIN pg_am a ON a.oid = c.relam JOIN pg_namespace n ON n.oid = c.relnamespace "
            "WHERE a.amname = 'btree' AND n.nspname = 'public'")]
        assert len(indexes) >= len(tables)  # every table has its primary key at least
        for index in indexes:
            db.execute("SELECT bt_index_check(%s::regclass, true)", (index,))  # raises on corruption
        return counts


def checked(server: Server, data_dir) -> dict:
    return postgres_checked(server.database_url) if server.database_url else sqlite_checked(data_dir)


@pytest.fixture(params=["sqlite", "postgresql"])
def database_url(request):
    return request.getfixturevalue("postgres").new_database() if request.param == "postgresql" else None


def burst(server: Server, log: Log, plan_id: int, bounds, i: int, stop: threading.Event) -> None:
    """Hazard adds and waypoint PUTs as fast as they are answered, until the server is gone."""
    x0, y0, x1, y1 = bounds
    rng = np.random.default_rng(i)
    k = 0
    with server.client() as c:
        while not stop.is_set():
            k += 1
            try:
                if k % 3:
                    x, y = x0 + 5 + rng.random() * (x1 - x0 - 10), y0 + 5 + rng.random() * (y1 - y0 - 10)
                    write(c, log, plan_id, "add", {"x": x, "y": y, "radius": 1.5, "comment": f"w{i} #{k}"}, worker=i)
                else:
                    write(c, log, plan_id, "waypoints", [{"x": x0 + 5 + i, "y": y0 + 5 + k}], worker=i)
            except httpx.TransportError:  # killed: this write's fate is unknown, and need not be kept
                return


def events(server: Server, plan_id: int, count: int) -> list[dict]:
    url = server.url.replace("http", "ws") + f"/api/plans/{plan_id}/events?after=0"
    with connect(url, additional_headers={"Authorization": f"Bearer {server.token}"}, open_timeout=10) as ws:
        return [json.loads(ws.recv(timeout=10)) for _ in range(count)]


def test_sigkill_mid_burst_keeps_every_acknowledged_write(tmp_path, database_url):
    server = Server(tmp_path, database_url=database_url)
    with server.client() as c:
        plan_id, bounds = new_plan(c, "crash")
        start = c.get(f"/api/plans/{plan_id}").json()["revision"]
    log, stop = Log(), threading.Event()
    threads = [threading.Thread(target=burst, args=(server, log, plan_id, bounds, i, stop)) for i in range(WRITERS)]
    for t in threads:
        t.start()
    try:
        while len(log.acks) < KILL_AFTER and all(t.is_alive() for t in threads):
            time.sleep(0.01)
        kill(server)
    finally:
        stop.set()
        for t in threads:
            t.join(30)
    assert log.unexpected == [] and len(log.acks) >= KILL_AFTER
    counts = checked(server, tmp_path)  # while stopped: the state the crash left
    assert counts["hazards"] >= sum(a.op == "add" for a in log.acks)

    server = restart(server, tmp_path)
    try:
        with server.client() as c:
            hazards, waypoints, revision = stored(c, plan_id)
            acked = max(a.revision for a in log.acks)
            assert acked <= revision <= acked + WRITERS  # at most one unanswered write per writer landed
            for ack in (a for a in log.acks if a.op == "add"):
                assert hazards[ack.hazard_id] == ack.body
            log_ = events(server, plan_id, 1 + revision - start)[1:]
            assert [e["revision"] for e in log_] == list(range(start + 1, revision + 1))
            by_revision = {e["revision"]: e for e in log_}
            for ack in log.acks:  # the change log has every acknowledged write, as it was acknowledged
                event = by_revision[ack.revision]
                if ack.op == "add":
                    assert event["kind"] == "hazard_added" and event["payload"]["hazard"]["id"] == ack.hazard_id
                else:
                    assert event["kind"] == "waypoints_set" and event["payload"]["waypoints"] == ack.body
            # and the plan is what its log says, including a write that landed unanswered
            assert set(hazards) == {e["payload"]["hazard"]["id"] for e in log_ if e["kind"] == "hazard_added"}
            assert waypoints == [e for e in log_ if e["kind"] == "waypoints_set"][-1]["payload"]["waypoints"]
            r = c.put(f"/api/plans/{plan_id}/waypoints", headers={"If-Match": f'"{revision}"'},
                      json={"waypoints": [{"x": bounds[0] + 1, "y": bounds[1] + 1}]})
            assert r.status_code == 200 and r.json()["revision"] == revision + 1
    finally:
        server.stop()


def sparse_dem(path, size: int) -> bytes:
    """A valid GeoTIFF of size x size cells, nearly all nodata: a tiny file that takes a while to import."""
    import rasterio
    from affine import Affine

    with rasterio.open(path, "w", driver="GTiff", width=size, height=size, count=1, dtype="float32",
                       crs="EPSG:32633", transform=Affine(1, 0, 5e5, 0, -1, 4e6), tiled=True, blockxsize=1024,
                       blockysize=1024, SPARSE_OK=True, compress="deflate", nodata=-32767) as dst:
        dst.write(np.full((1, 64, 64), 100.0, np.float32), window=((0, 64), (0, 64)))
    return path.read_bytes()


class SlowFile:
    """A file that trickles out: the upload is still arriving when the server dies."""

    def __init__(self, data: bytes, chunk: int = 1 << 16, pause: float = 0.01):
        self.data, self.pos, self.chunk, self.pause = data, 0, chunk, pause

    def read(self, n: int = -1) -> bytes:
        time.sleep(self.pause)
        end = len(self.data) if n is None or n < 0 else self.pos + min(n, self.chunk)
        out, self.pos = self.data[self.pos:end], end
        return out


def files_under(*folders) -> set[str]:
    keep = {"wits.db", "wits.db-wal", "wits.db-shm", "wits.db.startup-lock"}
    return {os.path.relpath(os.path.join(d, f), folders[0]) for top in folders for d, _s, fs in os.walk(top)
            for f in fs if f not in keep and not f.endswith(".log")}


def upload_in_thread(server: Server, files: dict) -> threading.Thread:
    def post():
        try:
            with server.client() as c:
                c.post("/api/terrains", data={"name": "cut short"}, files=files)
        except httpx.TransportError:
            pass

    thread = threading.Thread(target=post)
    thread.start()
    return thread


@pytest.mark.parametrize("moment", ["while the file arrives", "while it is imported"])
def test_sigkill_during_a_terrain_upload_leaves_no_half_imported_terrain(tmp_path, database_url, moment):
    data_dir, tmp = tmp_path / "data", tmp_path / "tmp"
    data_dir.mkdir()
    tmp.mkdir()
    server = Server(data_dir, database_url=database_url, TMPDIR=str(tmp), WITS_DEMO_PLAN="0")
    with server.client() as c:
        terrains = c.get("/api/terrains").json()
    before = files_under(data_dir, tmp)
    if moment == "while the file arrives":
        noise = np.random.default_rng(3).normal(0, 1, 5_000_000).astype(np.float32).tobytes()  # 20 MB, ~3 s
        slow = SlowFile(noise)
        thread = upload_in_thread(server, {"dem": ("slow.tif", slow)})
        deadline = time.monotonic() + 60
        while slow.pos < len(noise) // 8 and time.monotonic() < deadline:  # until the body is well under way
            time.sleep(0.005)
        assert 0 < slow.pos < len(noise)  # the kill comes mid-body
    else:
        dem = sparse_dem(tmp_path / "big.tif", 6000)  # 36 M cells: a second or so of streaming into the cache
        thread = upload_in_thread(server, {"dem": ("big.tif", dem)})
        deadline = time.monotonic() + 60
        while not list((data_dir / "incoming").glob("*/cache/dem/*.part")) and time.monotonic() < deadline:
            time.sleep(0.005)
        assert list((data_dir / "incoming").glob("*/cache/dem/*.part")), "the import was never seen under way"
    kill(server)
    thread.join(30)
    checked(server, data_dir)

    server = restart(server, data_dir)
    try:
        with server.client() as c:
            assert c.get("/api/terrains").json() == terrains
        assert files_under(data_dir, tmp) == before  # the interrupted upload's workspace was swept at start
    finally:
        server.stop()


CHILD_UPLOAD = """
import sys, time
from wits.terrains.uploads import accept_upload

class Endless:  # an upload that never finishes arriving
    def read(self, n):
        time.sleep(0.01)
        return b"x" * 1024

accept_upload(sys.argv[1], Endless(), "endless.tif")
"""


def test_the_start_up_sweep_spares_a_live_upload_of_another_process_and_removes_a_dead_ones(tmp_path):
    import subprocess
    import sys

    from wits.terrains.uploads import sweep_incoming

    child = subprocess.Popen([sys.executable, "-c", CHILD_UPLOAD, str(tmp_path)])
    try:
        deadline = time.monotonic() + 30
        while not list(tmp_path.glob("incoming/*/dem-upload.tif")) and time.monotonic() < deadline:
            time.sleep(0.01)
        (live,) = (tmp_path / "incoming").iterdir()
        assert sweep_incoming(tmp_path) == 0 and live.exists()  # its process holds the lock
    finally:
        child.kill()
        child.wait(10)
    assert sweep_incoming(tmp_path) == 1 and list((tmp_path / "incoming").iterdir()) == []
