"""POST /api/plans/{id}/repair on a real server: a proposal (or where it is blocked), never stored."""
import math

import numpy as np
import pytest

import wits
from server import shared_server

TERRAIN = wits.Terrain.synthetic(seed=1, size_m=100.0, cell_size=0.1)  # the first start's default terrain
START, GOAL = (20.0, 50.0), (80.0, 50.0)


@pytest.fixture(scope="module")
def server(request):
    return shared_server(request)



def new_plan(admin, name):
    """A plan of its own on the default terrain (seed 1, 100 m), so tests do not share hazards."""
    first = admin.get("/api/plans").json()[0]
    r = admin.post("/api/plans", json={"name": name, "terrain_id": first["terrain_id"], "rover": "m2020"})
    assert r.status_code == 201, r.text
    return r.json()


def put_waypoints(admin, pid, points):
    rev = admin.get(f"/api/plans/{pid}").json()["revision"]
    r = admin.put(f"/api/plans/{pid}/waypoints", json={"waypoints": [{"x": x, "y": y} for x, y in points],
                                                       "revision": rev})
    assert r.status_code == 200, r.text
    return r.json()["revision"]


def add_hazards(admin, pid, hazards):
    for h in hazards:
        r = admin.post(f"/api/plans/{pid}/hazards", json=h)
        assert r.status_code == 201, r.text
    return [wits.Hazard(x=h["x"], y=h["y"], z=h["z"], radius=h["radius"])
            for h in admin.get(f"/api/plans/{pid}/hazards").json()]


FIELD = [{"x": 50, "y": 50 + dy, "radius": 1.0, "comment": f"rock {k}"} for k, dy in enumerate((-6, -3, 0, 3, 6))] + \
        [{"x": 40, "y": 44, "radius": 1.2}, {"x": 62, "y": 55, "radius": 1.2}]


def all_safe(points, hazards):
    r = wits.simulate(TERRAIN, "m2020", points, hazards)
    return bool((r.samples.hazard_class == "safe").all()) and r.summary["violations"] == 0 and \
        all(t["class"] == "safe" and not t["flags"] for t in r.turns)


def test_a_repair_proposes_a_safe_path_and_stores_nothing(admin):
    plan = new_plan(admin, "through the rocks")
    pid = plan["id"]
    hazards = add_hazards(admin, pid, FIELD)
    rev = put_waypoints(admin, pid, [START, GOAL])
    assert not all_safe([START, GOAL], hazards)
    r = admin.post(f"/api/plans/{pid}/repair")
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["ok"] is True and body["message"] == "" and body["blocked_at"] is None
    assert body["revision"] == rev
    points = [(w["x"], w["y"]) for w in body["waypoints"]]
    assert points[0] == START and points[-1] == GOAL and 3 <= len(points) <= 8
    length = sum(math.dist(a, b) for a, b in zip(points, points[1:]))
    assert body["length_m"] == pytest.approx(length) and body["original_length_m"] == pytest.approx(60.0)
    assert 60.0 <= length <= 1.5 * 60.0
    summary = body["summary"]
    assert summary["worst_class"] == "safe" and summary["violations"] == 0
    assert summary["length_m"] == pytest.approx(length) and summary["safe_m"] == pytest.approx(length)
    assert all_safe(points, hazards)  # an independent simulation of the proposal
    assert admin.get(f"/api/plans/{pid}").json()["revision"] == rev  # nothing stored
    # Accepting is the ordinary waypoints write; the plan's own simulation is then green.
    put_waypoints(admin, pid, points)
    assert admin.get(f"/api/plans/{pid}/simulation").json()["summary"]["worst_class"] == "safe"


def test_keep_waypoints_goes_through_the_plans_waypoint(admin):
    pid = new_plan(admin, "via a waypoint")["id"]
    hazards = add_hazards(admin, pid, FIELD)
    via = (50.0, 40.0)
    put_waypoints(admin, pid, [START, via, GOAL])
    body = admin.post(f"/api/plans/{pid}/repair", json={"keep_waypoints": True}).json()
    points = [(w["x"], w["y"]) for w in body["waypoints"]]
    assert body["ok"] and via in points and points[0] == START and points[-1] == GOAL
    assert all_safe(points, hazards)
    free = admin.post(f"/api/plans/{pid}/repair", json={"keep_waypoints": False}).json()
    assert free["ok"] and via not in [(w["x"], w["y"]) for w in free["waypoints"]]


def test_a_walled_in_goal_answers_ok_false_with_where(admin):
    pid = new_plan(admin, "walled in")["id"]
    wall = [{"x": GOAL[0] + 7 * math.cos(a), "y": GOAL[1] + 7 * math.sin(a), "radius": 1.0, "comment": "wall"}
            for a in np.linspace(0, 2 * math.pi, 24, endpoint=False)]
    add_hazards(admin, pid, wall)
    put_waypoints(admin, pid, [START, GOAL])
    r = admin.post(f"/api/plans/{pid}/repair")
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["ok"] is False and body["waypoints"] == [] and body["length_m"] is None
    assert body["message"].startswith("no safe path") and "'wall'" in body["message"]
    gap = math.dist((body["blocked_at"]["x"], body["blocked_at"]["y"]), GOAL)
    assert 7.0 < gap < 7.0 + 1.0 + 1.0 + 2.2 + 1.0  # just outside the ring: wall, safe distance, footprint


def test_a_viewer_may_not_repair_and_a_one_waypoint_plan_is_refused(server, admin):
    pid = new_plan(admin, "one point")["id"]
    put_waypoints(admin, pid, [START])
    r = admin.post(f"/api/plans/{pid}/repair")
    assert r.status_code == 422 and r.json()["error"]["field"] == "waypoints", r.text
    r = admin.post(f"/api/plans/{pid}/repair", json={"keep": True})
    assert r.status_code == 422 and r.json()["error"]["field"] == "keep", r.text
    assert admin.post("/api/users", json={"username": "watcher", "password": "a long password",
                                          "role": "viewer"}).status_code == 201
    token = admin.post("/api/users/watcher/tokens", json={"name": "test"}).json()["token"]
    with server.client(token) as viewer:
        r = viewer.post(f"/api/plans/{pid}/repair")
        assert r.status_code == 403 and r.json()["error"]["code"] == "forbidden"
    with server.client(token=None) as anonymous:
        assert anonymous.post(f"/api/plans/{pid}/repair").status_code == 401
    assert admin.post("/api/plans/9999/repair").status_code == 404


@pytest.mark.parametrize("sent", [0, 1, "true", "yes"])
def test_keep_waypoints_is_true_or_false_not_a_number_or_a_word(admin, sent):
    """JSON Schema says boolean; pydantic's lax mode took 0 and "yes" as false and true (found by the
    fuzzing, with the chain's routed plan as plan 1). Refused with the field named, before any work."""
    plan = new_plan(admin, f"repair strict {sent!r}")
    put_waypoints(admin, plan["id"], [START, GOAL])
    for path, body in ((f"/api/plans/{plan['id']}/repair", {"keep_waypoints": sent}),
                       ("/api/jobs", {"kind": "repair", "plan_id": plan["id"], "keep_waypoints": sent})):
        r = admin.post(path, json=body)
        assert r.status_code == 422 and r.json()["error"]["field"] == "keep_waypoints", (path, r.text)
