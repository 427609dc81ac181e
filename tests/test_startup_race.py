"""Replicas started at the same moment on a fresh database: all come up, and the first start happens once.

Without the start-up lock the second process died on a duplicate ``alembic_version`` table or a
duplicate ``admin`` user (seen 3 times in 3 tries on PostgreSQL before the fix).
"""
import threading

import pytest
from sqlalchemy import create_engine, text

from server import Server


def start_together(count, data_dir, database_url):
    """Launch ``count`` servers from threads so their processes start within milliseconds of each other."""
    started, barrier = [None] * count, threading.Barrier(count)

    def start(i):
        barrier.wait()
        try:
            started[i] = Server(data_dir, database_url=database_url)
        except Exception as exc:  # noqa: BLE001 - reported below with the server's log
            started[i] = exc

    threads = [threading.Thread(target=start, args=(i,)) for i in range(count)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return started


@pytest.mark.parametrize("backend", ["postgresql", "sqlite"])
def test_three_processes_starting_at_once_on_a_fresh_database(backend, request, tmp_path):
    url = request.getfixturevalue("postgres").new_database() if backend == "postgresql" else None
    servers = start_together(3, tmp_path, url)
    running = [s for s in servers if isinstance(s, Server)]
    try:
        failures = [str(s)[-2000:] for s in servers if not isinstance(s, Server)]
        assert not failures, failures
        for server in running:
            with server.client() as c:
                assert c.get("/api/me").json() == {"username": "admin", "role": "admin"}
                assert len(c.get("/api/plans").json()) == 1
        engine = create_engine(url or f"sqlite:///{tmp_path / 'wits.db'}")
        with engine.connect() as db:
            assert db.execute(text("SELECT username, role FROM users")).all() == [("admin", "admin")]
            assert db.scalar(text("SELECT count(*) FROM api_tokens")) == 1
            assert db.scalar(text("SELECT count(*) FROM terrains")) == 1
            assert db.scalar(text("SELECT count(*) FROM alembic_version")) == 1
        engine.dispose()
    finally:
        for server in running:
            server.stop()
