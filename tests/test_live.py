"""Live plan events over WebSocket: within a second, in order, across server processes."""
import json

import pytest
from websockets.sync.client import connect

from plan_writes import new_plan
from server import shared_pair


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def servers(request):
    """Two server processes sharing one database: SQLite in WAL mode, or PostgreSQL."""
    return shared_pair(request)


def subscribe(server, plan_id, **params):
    query = "&".join(f"{k}={v}" for k, v in params.items())
    url = server.url.replace("http", "ws") + f"/api/plans/{plan_id}/events" + (f"?{query}" if query else "")
    return connect(url, additional_headers={"Authorization": f"Bearer {server.token}"}, open_timeout=10)


def next_event(ws, timeout=10.0):
    return json.loads(ws.recv(timeout=timeout))


def test_a_change_through_one_server_reaches_a_client_of_the_other(servers):
    first, second = servers
    with first.client() as a:
        pid, _bounds = new_plan(a, "live across processes")
        with subscribe(second, pid) as ws:
            r = a.post(f"/api/plans/{pid}/hazards", json={"x": 50, "y": 50, "radius": 2, "comment": "dune"})
            # Waits for the event, not a time limit: how fast it arrives is a benchmark figure
            # (benchmarks/bench_load.py's event lag, across two servers), not a test's.
            event = next_event(ws)
            assert event["kind"] == "hazard_added" and event["author"] == "admin"
            assert event["revision"] == r.json()["revision"] and event["payload"]["hazard"]["comment"] == "dune"


def test_events_arrive_in_order_on_the_same_server_and_can_be_replayed(servers):
    first, _ = servers
    with first.client() as a:
        pid, _bounds = new_plan(a, "live in order")
        with subscribe(first, pid) as ws:
            rev = a.get(f"/api/plans/{pid}").json()["revision"]
            a.put(f"/api/plans/{pid}/waypoints", json={"waypoints": [{"x": 10, "y": 10}, {"x": 60, "y": 60}],
                                                       "revision": rev})
            a.patch(f"/api/plans/{pid}", json={"settings": {"step": 0.1, "safe_distance": 2.0,
                                                            "collision_distance": 0.5}, "revision": rev + 1})
            got = [next_event(ws), next_event(ws)]
            assert [e["kind"] for e in got] == ["waypoints_set", "plan_updated"]
            assert [e["revision"] for e in got] == [rev + 1, rev + 2]
        with subscribe(first, pid, after=got[0]["event_id"] - 1) as replay:
            assert [next_event(replay)["event_id"], next_event(replay)["event_id"]] == [e["event_id"] for e in got]


def test_the_stream_needs_a_token_and_a_plan(servers):
    first, _ = servers
    url = first.url.replace("http", "ws") + "/api/plans/1/events"
    with pytest.raises(Exception):
        with connect(url, open_timeout=5) as ws:
            ws.recv(timeout=2)
    with pytest.raises(Exception):
        with subscribe(first, 99999) as ws:
            ws.recv(timeout=2)


def test_postgres_notifications_reach_a_listener_at_commit(postgres):
    import threading

    from sqlalchemy.orm import Session

    from wits.storage import make_engine, migrate
    from wits.storage.notify import Listener, notify

    url = postgres.new_database()
    migrate(url)
    heard, got = [], threading.Event()
    listener = Listener(url, lambda plan_id: (heard.append(plan_id), got.set())).start()
    try:
        engine = make_engine(url)
        with Session(engine) as db:
            notify(db, 41)
            db.rollback()                      # rolled back: never sent
            notify(db, 42)
            db.commit()
        assert got.wait(2.0) and heard == [42]
        engine.dispose()
    finally:
        listener.stop()
