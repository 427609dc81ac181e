"""No lost updates: many clients editing one plan's hazards and waypoints at once, on real servers.

Each client reads the revision, writes with it and, refused with 409, reads again and retries. Then:
every acknowledged write is in the stored plan (replayed here from the acknowledgements alone), the
acknowledged revisions are exactly the revisions the plan went through (unique, gap-free, increasing
per client), every refusal was a 409 naming a newer revision, and the event log tells the same story.
Runs on SQLite and PostgreSQL, with one server process and with two sharing the database; the
races of two writes on one revision run across the two processes. The same servers then run the
stateful model of clients writing from the versions they read (tests/version_model.py): a write is
refused exactly when its own object changed since, and the event log replays to the stored plan.
"""
import json
import random
import threading
from concurrent.futures import ThreadPoolExecutor

import pytest
from websockets.sync.client import connect

from plan_writes import Log, new_plan, replay, stored, write
from server import shared_pair

WORKERS = 8
WRITES_EACH = 12          # 96 acknowledged writes per run, 384 in all
KIND = {"add": "hazard_added", "update": "hazard_updated", "delete": "hazard_deleted", "waypoints": "waypoints_set"}


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def servers(request):
    """Two server processes on one database (SQLite in WAL mode, or PostgreSQL)."""
    return shared_pair(request)


def worker(server, log: Log, plan_id: int, bounds, i: int) -> None:
    """Adds, edits and deletes its own hazards and sets the waypoints, in a seeded random order."""
    rng = random.Random(i)
    x0, y0, x1, y1 = bounds
    mine = []
    with server.client() as c:
        for k in range(WRITES_EACH):
            choice = rng.choice(["add", "add", "update", "delete", "waypoints"]) if mine else "add"
            if choice == "add":
                body = {"x": x0 + 5 + rng.random() * (x1 - x0 - 10), "y": y0 + 5 + rng.random() * (y1 - y0 - 10),
                        "radius": round(0.5 + rng.random() * 3, 3), "comment": f"worker {i} hazard {k}"}
                ack = write(c, log, plan_id, "add", body, worker=i)
                if ack:
                    mine.append(ack.hazard_id)
            elif choice == "update":
                hid = rng.choice(mine)
                body = {"x": x0 + 10 + i, "y": y0 + 10 + k, "radius": 1.0 + k / 10, "comment": f"worker {i} edit {k}"}
                write(c, log, plan_id, "update", body, hazard_id=hid, worker=i)
            elif choice == "delete":
                hid = mine.pop(rng.randrange(len(mine)))
                write(c, log, plan_id, "delete", hazard_id=hid, worker=i)
            else:
                route = [{"x": x0 + 5 + i, "y": y0 + 5 + k}, {"x": (x0 + x1) / 2, "y": (y0 + y1) / 2}]
                write(c, log, plan_id, "waypoints", route, worker=i)


def events_since(server, plan_id: int, after: int, count: int, timeout: float = 10) -> list[dict]:
    url = server.url.replace("http", "ws") + f"/api/plans/{plan_id}/events?after={after}"
    with connect(url, additional_headers={"Authorization": f"Bearer {server.token}"}, open_timeout=10) as ws:
        return [json.loads(ws.recv(timeout=timeout)) for _ in range(count)]


@pytest.mark.parametrize("processes", [1, 2])
def test_concurrent_edits_lose_nothing_and_conflicts_are_409(servers, processes):
    servers = servers[:processes]  # the clients of one process, or spread over both
    with servers[0].client() as c:
        plan_id, bounds = new_plan(c, "contended")
        start = c.get(f"/api/plans/{plan_id}").json()["revision"]
    log = Log()
    with ThreadPoolExecutor(WORKERS) as pool:
        for f in [pool.submit(worker, servers[i % len(servers)], log, plan_id, bounds, i) for i in range(WORKERS)]:
            f.result()

    assert log.unexpected == []
    assert len(log.acks) == WORKERS * WRITES_EACH
    assert log.attempts == len(log.acks) + len(log.conflicts)
    assert log.conflicts, "the clients never collided: the test proves nothing"
    for refusal in log.conflicts:  # a 409 says why and names a newer revision
        assert refusal["error"]["code"] == "stale_revision" and refusal["error"]["field"] == "revision"
        assert refusal["error"]["current_revision"] > refusal["based_on"]

    revisions = [a.revision for a in log.acks]
    assert sorted(revisions) == list(range(start + 1, start + 1 + len(log.acks)))  # unique, no gaps
    assert all(a.revision == a.based_on + 1 for a in log.acks)
    for i in range(WORKERS):
        own = [a.revision for a in log.acks if a.worker == i]  # in the order the client saw them
        assert own == sorted(own) and len(set(own)) == len(own)

    hazards, waypoints = replay(log.acks)
    for s in servers:  # every process serves the same, complete state
        with s.client() as c:
            got_hazards, got_waypoints, revision = stored(c, plan_id)
        assert revision == start + len(log.acks)
        assert got_hazards == {hid: {k: body[k] for k in ("x", "y", "radius", "comment")}
                               for hid, body in hazards.items()}
        assert got_waypoints == waypoints

    by_revision = {a.revision: a for a in log.acks}
    for event in events_since(servers[-1], plan_id, 0, 1 + len(log.acks))[1:]:  # after plan_created
        ack = by_revision.pop(event["revision"])
        assert event["kind"] == KIND[ack.op] and event["author"] == "admin"
        if ack.op in ("add", "update"):
            assert event["payload"]["hazard"]["id"] == ack.hazard_id
            assert event["payload"]["hazard"]["comment"] == ack.body["comment"]
        elif ack.op == "delete":
            assert event["payload"]["hazard_id"] == ack.hazard_id
        else:
            assert event["payload"]["waypoints"] == ack.body
    assert by_revision == {}
    with pytest.raises(TimeoutError):  # and nothing else happened to the plan
        events_since(servers[-1], plan_id, 0, 2 + len(log.acks), timeout=0.5)


def test_an_edit_and_a_delete_of_one_hazard_on_one_revision_one_wins_the_other_gets_409(servers):
    """Both based on the same revision: whichever lands second is stale, never a 404 or a 500."""
    with servers[0].client() as c:
        plan_id, (x0, y0, _x1, _y1) = new_plan(c, "update against delete")
    clients = [servers[i % len(servers)].client() for i in range(2)]
    outcomes = []
    try:
        for round_ in range(10):
            r = clients[0].post(f"/api/plans/{plan_id}/hazards", json={"x": x0 + 20, "y": y0 + 20, "radius": 1})
            hid, revision = r.json()["hazard"]["id"], r.json()["revision"]
            headers = {"If-Match": f'"{revision}"'}
            barrier = threading.Barrier(2)

            def edit():
                barrier.wait()
                return clients[0].put(f"/api/plans/{plan_id}/hazards/{hid}", headers=headers,
                                      json={"x": x0 + 21, "y": y0 + 21, "radius": 2, "comment": "edited"})

            def delete():
                barrier.wait()
                return clients[1].delete(f"/api/plans/{plan_id}/hazards/{hid}", headers=headers)

            with ThreadPoolExecutor(2) as pool:
                answers = [f.result() for f in (pool.submit(edit), pool.submit(delete))]
            statuses = sorted(a.status_code for a in answers)
            outcomes.append(statuses)
            assert statuses == [200, 409], [a.text for a in answers]
            kept = clients[0].get(f"/api/plans/{plan_id}/hazards").json()
            assert [h["comment"] for h in kept if h["id"] == hid] == (["edited"] if answers[0].is_success else [])
    finally:
        for client in clients:
            client.close()


def test_a_write_racing_the_plans_deletion_on_one_revision_is_refused_cleanly(servers):
    """Whichever lands first wins; the other is refused as stale (409) or finds the plan gone (404)."""
    clients = [servers[i % len(servers)].client() for i in range(2)]
    try:
        for round_, write in enumerate(["waypoints", "hazard", "rename"] * 3):
            plan_id, (x0, y0, _x1, _y1) = new_plan(clients[0], f"doomed {round_}")
            headers = {"If-Match": f'"{clients[0].get(f"/api/plans/{plan_id}").json()["revision"]}"'}
            barrier = threading.Barrier(2)

            def change():
                barrier.wait()
                if write == "waypoints":
                    return clients[0].put(f"/api/plans/{plan_id}/waypoints", headers=headers,
                                          json={"waypoints": [{"x": x0 + 5, "y": y0 + 5}]})
                if write == "hazard":
                    return clients[0].post(f"/api/plans/{plan_id}/hazards", headers=headers,
                                           json={"x": x0 + 5, "y": y0 + 5, "radius": 1})
                return clients[0].patch(f"/api/plans/{plan_id}", headers=headers, json={"name": "renamed"})

            def delete():
                barrier.wait()
                return clients[1].delete(f"/api/plans/{plan_id}", headers=headers)

            with ThreadPoolExecutor(2) as pool:
                changed, deleted = (f.result() for f in (pool.submit(change), pool.submit(delete)))
            if deleted.is_success:
                assert changed.status_code in (404, 409), (write, changed.text)
            else:
                assert changed.is_success and deleted.status_code == 409, (write, changed.text, deleted.text)
            assert clients[0].get(f"/api/plans/{plan_id}").status_code == (200 if changed.is_success else 404)
    finally:
        for client in clients:
            client.close()


@pytest.mark.parametrize("processes", [1, 2])
def test_clients_editing_from_what_they_read_conflict_only_on_the_same_object(servers, processes):
    """Random interleavings (hypothesis, stateful) of 2-4 clients' hazard adds, edits and deletes, waypoint
    and settings changes, each based on the versions that client last read (tests/version_model.py)."""
    from hypothesis import HealthCheck, settings
    from hypothesis.stateful import run_state_machine_as_test

    from version_model import PlanEditors

    class Editors(PlanEditors):
        pass

    Editors.servers = servers[:processes]
    Editors.events_since = staticmethod(events_since)
    run_state_machine_as_test(Editors, settings=settings(max_examples=8, stateful_step_count=30, deadline=None,
                                                         suppress_health_check=list(HealthCheck)))
