"""``GET /api/plans/{id}/state``: a plan opened in one request, on the worker's shared servers (SQLite and
PostgreSQL). Its parts equal the separate resources read at the same revision, and they never mix
revisions, even while others write."""
import threading

import pytest

import wits
from server import shared_plan_fixtures


server, admin, terrain = shared_plan_fixtures("state.terrain", 5)


def new_plan(admin, terrain, name, route=True):
    plan = admin.post("/api/plans", json={"name": name, "terrain_id": terrain["id"]}).json()
    rev = plan["revision"]
    for k, (x, y) in enumerate([(20, 21), (12, 15)]):
        admin.post(f"/api/plans/{plan['id']}/hazards", json={"x": x, "y": y, "radius": 1 + k, "comment": f"rock {k}",
                                                             "revision": rev}).raise_for_status()
        rev += 1
    if route:
        admin.put(f"/api/plans/{plan['id']}/waypoints", json={"waypoints": [{"x": 5, "y": 20}, {"x": 35, "y": 20},
                                                                            {"x": 35, "y": 8}], "revision": rev})
    return plan["id"]


def separate(admin, pid):
    return {"plan": admin.get(f"/api/plans/{pid}").json(), "hazards": admin.get(f"/api/plans/{pid}/hazards").json(),
            "waypoints": admin.get(f"/api/plans/{pid}/waypoints").json(),
            "simulation": admin.get(f"/api/plans/{pid}/simulation").json()}


@pytest.mark.parametrize("route", [True, False], ids=["a route", "no route yet"])
def test_the_state_equals_the_separate_resources_of_its_revision(admin, terrain, route):
    pid = new_plan(admin, terrain, f"state.equal.{route}", route)
    r = admin.get(f"/api/plans/{pid}/state")
    assert r.status_code == 200 and r.headers["content-type"] == "application/json", r.text
    state, parts = r.json(), separate(admin, pid)
    revision = parts["plan"]["revision"]
    assert r.headers["etag"] == f'"v{revision}"'
    assert state["revision"] == revision == parts["waypoints"]["revision"] == parts["simulation"]["revision"]
    assert state["plan"]["waypoints_version"] == parts["waypoints"]["version"]
    assert state["plan"] == parts["plan"]
    assert state["hazards"] == parts["hazards"] and [h["comment"] for h in state["hazards"]] == ["rock 0", "rock 1"]
    assert state["waypoints"] == parts["waypoints"]["waypoints"]
    assert state["simulation"] == parts["simulation"]
    assert (state["simulation"]["samples"] is None) == (not route)


def test_the_client_reads_the_state_with_numpy_columns(server, terrain, admin):
    pid = new_plan(admin, terrain, "state.client")
    with wits.Client(server.url, server.token) as client:
        state = client.plan_state(pid)
        alone = client.simulation(pid)
    assert isinstance(state, wits.client.PlanState)
    assert state.revision == state.plan.revision == state.waypoints.revision == state.simulation.revision
    assert [h.comment for h in state.hazards] == ["rock 0", "rock 1"]
    assert state.waypoints.array().tolist() == [[5.0, 20.0], [35.0, 20.0], [35.0, 8.0]]
    assert (state.simulation.samples.pitch_deg.tolist() == alone.samples.pitch_deg.tolist())
    assert state.simulation.summary == alone.summary


def test_states_read_while_others_write_never_mix_revisions(admin, terrain):
    """Each answer is one revision throughout: its hazards and waypoints are the ones the writer had made
    by then (the writer's n-th write adds hazard n and moves the start to x = n), and its simulation is
    of that revision."""
    pid = new_plan(admin, terrain, "state.racing")
    base = admin.get(f"/api/plans/{pid}").json()["revision"]
    done, states = threading.Event(), []

    def writer():
        rev = base
        for n in range(1, 9):
            r = admin.post(f"/api/plans/{pid}/hazards", json={"x": 30, "y": 30, "radius": 0.5, "comment": f"w{n}",
                                                              "revision": rev})
            rev = r.json()["revision"]
            admin.put(f"/api/plans/{pid}/waypoints", json={"waypoints": [{"x": 5 + n, "y": 20}, {"x": 35, "y": 20}],
                                                           "revision": rev}).raise_for_status()
            rev += 1
        done.set()

    thread = threading.Thread(target=writer)
    thread.start()
    while not done.is_set():
        states.append(admin.get(f"/api/plans/{pid}/state").json())
    thread.join()
    states.append(admin.get(f"/api/plans/{pid}/state").json())
    assert len({s["revision"] for s in states}) > 2, "the reads did not overlap the writes"
    for s in states:
        steps = s["revision"] - base  # two revisions per round: the hazard, then the waypoints
        added = [h["comment"] for h in s["hazards"]][2:]
        assert added == [f"w{n}" for n in range(1, (steps + 1) // 2 + 1)], s["revision"]
        assert s["waypoints"][0]["x"] == (5 + steps // 2 if steps >= 2 else 5)
        assert s["plan"]["revision"] == s["simulation"]["revision"] == s["revision"]
        if s["simulation"]["samples"]:
            assert s["simulation"]["samples"]["x"][0] == pytest.approx(s["waypoints"][0]["x"])


def test_the_state_of_a_plan_that_is_not_there_is_404(admin):
    r = admin.get("/api/plans/987654/state")
    assert r.status_code == 404 and r.json()["error"]["field"] == "plan_id"


@pytest.mark.parametrize("path", ["state", "simulation"])
@pytest.mark.parametrize("accept, coding", [("gzip", "gzip"), ("gzip, deflate, br, zstd", "zstd"),
                                            ("zstd;q=0, gzip", "gzip")])
def test_cached_answers_are_sent_compressed_only_to_who_accepts_it(server, admin, terrain, path, accept, coding):
    """zstd to who accepts it (browsers do; it costs a third of gzip's CPU), else gzip, else as it is."""
    import gzip
    import json

    import httpx
    import zstandard

    pid = new_plan(admin, terrain, f"state.{coding}.{path}.{len(accept)}")
    url = f"{server.url}/api/plans/{pid}/{path}"
    auth = {"Authorization": f"Bearer {server.token}"}
    plain = httpx.get(url, headers={**auth, "Accept-Encoding": "identity"})
    assert plain.status_code == 200 and "content-encoding" not in plain.headers
    decode = gzip.decompress if coding == "gzip" else lambda b: zstandard.ZstdDecompressor().decompressobj().decompress(b)
    for _ in range(2):  # compressed once, then the same bytes again
        with httpx.stream("GET", url, headers={**auth, "Accept-Encoding": accept}) as packed:
            raw = b"".join(packed.iter_raw())
        assert packed.headers["content-encoding"] == coding and "Accept-Encoding" in packed.headers["vary"]
        assert len(raw) < len(plain.content) / 2
        assert json.loads(decode(raw)) == plain.json()


def test_a_new_plan_under_a_deleted_plans_id_gets_its_own_answers(server, admin, terrain):
    """Regression: the caches were keyed by (plan id, revision); SQLite gives a new plan the id of the
    deleted plan with the highest id, whose cached simulation was then sent for the new plan."""
    old = new_plan(admin, terrain, "state.reused.old")
    assert admin.get(f"/api/plans/{old}/simulation").json()["samples"]["x"][0] == 5.0
    old_state = admin.get(f"/api/plans/{old}/state").json()
    admin.delete(f"/api/plans/{old}", headers={"If-Match": f'"{old_state["revision"]}"'}).raise_for_status()
    new = admin.post("/api/plans", json={"name": "state.reused.new", "terrain_id": terrain["id"]}).json()
    rev = new["revision"]
    for k in range(2):  # the same number of changes as the old plan had, so the revision is the same
        rev = admin.post(f"/api/plans/{new['id']}/hazards", json={"x": 30, "y": 30, "radius": 0.5,
                                                                  "revision": rev}).json()["revision"]
    admin.put(f"/api/plans/{new['id']}/waypoints", json={"waypoints": [{"x": 8, "y": 10}, {"x": 30, "y": 10}],
                                                         "revision": rev}).raise_for_status()
    state = admin.get(f"/api/plans/{new['id']}/state").json()
    assert state["revision"] == old_state["revision"]
    if server.database_url is None:
        assert new["id"] == old, "SQLite reuses the highest id"
    assert state["plan"]["name"] == "state.reused.new" and state["simulation"]["samples"]["x"][0] == 8.0
    assert admin.get(f"/api/plans/{new['id']}/simulation").json()["samples"]["x"][0] == 8.0


def test_the_state_names_the_event_of_its_revision_so_a_stream_from_it_misses_nothing(admin, terrain, server):
    import json

    from websockets.sync.client import connect

    pid = new_plan(admin, terrain, "state.event_id")
    state = admin.get(f"/api/plans/{pid}/state").json()
    url = server.url.replace("http", "ws") + f"/api/plans/{pid}/events"
    headers = {"Authorization": f"Bearer {server.token}"}
    with connect(url + "?after=0", additional_headers=headers, open_timeout=10) as ws:
        log = [json.loads(ws.recv(timeout=10)) for _ in range(state["revision"])]
    assert log[-1]["revision"] == state["revision"] and state["event_id"] == log[-1]["event_id"]
    # A change committed after the state was read but before a socket opens is still told.
    admin.post(f"/api/plans/{pid}/hazards", json={"x": 30, "y": 30, "radius": 1}).raise_for_status()
    with connect(url + f"?after={state['event_id']}", additional_headers=headers, open_timeout=10) as ws:
        missed = json.loads(ws.recv(timeout=10))
    assert missed["kind"] == "hazard_added" and missed["revision"] == state["revision"] + 1


def test_a_plans_new_simulation_is_made_before_the_web_app_asks(admin, terrain, server):
    """After a change, the server makes the simulation of a plan that a web-app socket (?presence=1)
    follows, since all of them ask for it at once; one followed only by a plain event stream (a
    script's) or by nobody is made on its first read."""
    import json

    from websockets.sync.client import connect

    arrow = {"Accept": "application/vnd.apache.arrow.stream"}
    app_plan, stream_plan, alone = (new_plan(admin, terrain, f"state.warm.{k}") for k in ("app", "stream", "alone"))
    ws_url = server.url.replace("http", "ws") + "/api/plans/{}/events"
    auth = {"Authorization": f"Bearer {server.token}"}
    with connect(ws_url.format(app_plan) + "?presence=1", additional_headers=auth, open_timeout=10) as app_ws, \
            connect(ws_url.format(stream_plan), additional_headers=auth, open_timeout=10) as stream_ws:
        for pid in (app_plan, stream_plan, alone):
            admin.post(f"/api/plans/{pid}/hazards", json={"x": 25, "y": 12, "radius": 1}).raise_for_status()
        stream_ws.recv(timeout=10)  # the change, as followers hear of it
        revision = admin.get(f"/api/plans/{app_plan}").json()["revision"]
        # made in the background for the web-app socket, which is told so (the plain stream is not)
        while not ((m := json.loads(app_ws.recv(timeout=30))).get("type") == "simulation_ready"
                   and m["revision"] == revision):
            pass
        first = {pid: admin.get(f"/api/plans/{pid}/simulation", headers=arrow) for pid in (app_plan, stream_plan, alone)}
    assert [first[p].headers["x-cache"] for p in (app_plan, stream_plan, alone)] == ["hit", "miss", "miss"]
    assert admin.get(f"/api/plans/{alone}/simulation", headers=arrow).headers["x-cache"] == "hit"
    from wits.plans.columnar import from_arrow

    made_ahead = from_arrow(first[app_plan].content)  # the plan's simulation of its new revision
    assert made_ahead["revision"] == admin.get(f"/api/plans/{app_plan}").json()["revision"]
    assert made_ahead["summary"] == admin.get(f"/api/plans/{app_plan}/simulation").json()["summary"]
