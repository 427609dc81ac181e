"""POST /api/plans/{id}/detect over a real server on loopback: suggested hazards, never stored."""
import math

import pytest

import wits
from server import shared_server

FIELDS = {"x", "y", "z", "radius", "comment", "kind", "value"}


@pytest.fixture(scope="module")
def server(request):
    return shared_server(request)



@pytest.fixture(scope="module")
def first_plan(admin):
    """The plan a fresh server makes: m2020 on the synthetic terrain, seed 1, 100 m at 0.1 m."""
    return admin.get("/api/plans").json()[0]


def test_suggestions_come_with_their_fields_and_the_rovers_thresholds(admin, first_plan):
    pid = first_plan["id"]
    before = admin.get(f"/api/plans/{pid}").json()["revision"], admin.get(f"/api/plans/{pid}/hazards").json()
    r = admin.post(f"/api/plans/{pid}/detect")
    assert r.status_code == 200, r.text
    body = r.json()
    # m2020 by hand: one wheel diameter step, the 30° tilt limit, (0.60 - 0.15) / 3 m RMS, half a wheel
    # diameter for rocks, the footprint's 2.785 m length for the window.
    t = body["thresholds"]
    assert (t["step_m"], t["slope_deg"], t["rock_fraction"], t["rock_m"]) == (0.525, 30.0, 0.5, 0.2625)
    assert t["roughness_m"] == pytest.approx(0.15) and t["window_m"] == pytest.approx(2.785)
    assert body["cells"] == 1000 * 1000 and body["total"] == len(body["suggestions"]) and not body["truncated"]
    suggestions = body["suggestions"]
    assert suggestions, "the synthetic terrain has rocks and fresh craters"
    for s in suggestions:
        assert set(s) == FIELDS, s
        assert 0 <= s["x"] <= 100 and 0 <= s["y"] <= 100 and s["radius"] > 0
        assert s["kind"] in ("rock", "step", "slope", "rough") and s["comment"].startswith(s["kind"] + " ")
    # Each is near something the generator placed: a rock or a crater (within half a window of its rim).
    truth = wits.Terrain.synthetic(seed=1, size_m=100, cell_size=0.1).features
    rocks, craters = truth.rocks, truth.craters
    for s in suggestions:
        near_rock = any(math.hypot(s["x"] - x, s["y"] - y) <= d / 2 + 0.3 for x, y, d in
                        zip(rocks.x, rocks.y, rocks.diameter))
        near_crater = any(math.hypot(s["x"] - x, s["y"] - y) <= d / 2 + 1.45 + s["radius"] for x, y, d in
                          zip(craters.x, craters.y, craters.diameter))
        assert near_rock or near_crater, s
    # Nothing was stored.
    after = admin.get(f"/api/plans/{pid}").json()["revision"], admin.get(f"/api/plans/{pid}/hazards").json()
    assert after == before


def test_an_accepted_suggestion_is_an_ordinary_hazard_marked_auto(admin, first_plan):
    pid = first_plan["id"]
    s = admin.post(f"/api/plans/{pid}/detect").json()["suggestions"][0]
    r = admin.post(f"/api/plans/{pid}/hazards", json={"x": s["x"], "y": s["y"], "z": s["z"], "radius": s["radius"],
                                                      "comment": s["comment"], "source": "auto"})
    assert r.status_code == 201, r.text
    hazard = r.json()["hazard"]
    assert hazard["source"] == "auto" and hazard["comment"] == s["comment"] and hazard["radius"] == s["radius"]


def test_thresholds_and_region_are_the_callers(admin, first_plan):
    pid = first_plan["id"]
    lax = {"step_m": 50, "slope_deg": 89, "roughness_m": 50, "rock_fraction": 10}
    r = admin.post(f"/api/plans/{pid}/detect", json=lax)
    assert r.status_code == 200 and r.json()["suggestions"] == [] and r.json()["thresholds"]["step_m"] == 50
    box = [20.0, 30.0, 60.0, 50.0]
    r = admin.post(f"/api/plans/{pid}/detect", json={"region": box, "window_m": 2.0})
    assert r.status_code == 200, r.text
    assert r.json()["cells"] == 400 * 200 and r.json()["thresholds"]["window_m"] == 2.0
    assert all(box[0] - 2 <= s["x"] <= box[2] + 2 and box[1] - 2 <= s["y"] <= box[3] + 2
               for s in r.json()["suggestions"])


@pytest.mark.parametrize("body, field", [
    ({"step_m": -1}, "step_m"), ({"slope_deg": 90}, "slope_deg"), ({"rock_fraction": 0}, "rock_fraction"),
    ({"window_m": "big"}, "window_m"), ({"window_m": 1e4}, "window_m"), ({"region": [0, 0, 1]}, "region"),
    ({"region": [-50, 0, 10, 10]}, "region"), ({"region": [10, 10, 5, 20]}, "region"), ({"threshold": 1}, "threshold"),
])
def test_bad_thresholds_get_422_naming_the_field(admin, first_plan, body, field):
    r = admin.post(f"/api/plans/{first_plan['id']}/detect", json=body)
    assert r.status_code == 422 and r.json()["error"]["field"].startswith(field), r.text


def test_a_nan_threshold_is_refused(admin, first_plan):
    r = admin.post(f"/api/plans/{first_plan['id']}/detect", content=b'{"roughness_m": NaN}',
                   headers={"content-type": "application/json"})
    assert r.status_code == 422 and r.json()["error"]["field"] == "roughness_m", r.text


def test_a_viewer_may_not_and_an_unknown_plan_is_404(server, admin, first_plan):
    r = admin.post("/api/users", json={"username": "looker", "password": "a long password", "role": "viewer"})
    assert r.status_code == 201, r.text
    token = admin.post("/api/users/looker/tokens", json={"name": "test"}).json()["token"]
    with server.client(token) as viewer:
        r = viewer.post(f"/api/plans/{first_plan['id']}/detect")
        assert r.status_code == 403 and r.json()["error"]["code"] == "forbidden"
    with server.client(token=None) as anonymous:
        assert anonymous.post(f"/api/plans/{first_plan['id']}/detect").status_code == 401
    assert admin.post("/api/plans/9999/detect").status_code == 404
