"""The REST API over a real server on loopback with a real SQLite database."""
import numpy as np
import pytest

import wits
from server import shared_server


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def server(request):
    """The whole suite runs twice: on SQLite, and on a real PostgreSQL cluster."""
    return shared_server(request)



@pytest.fixture
def plan(admin):
    terrain = admin.post("/api/terrains/synthetic", json={"seed": 3, "size_m": 40, "cell_size": 0.1}).json()
    r = admin.post("/api/plans", json={"name": "test drive", "terrain_id": terrain["id"], "rover": "m2020"})
    assert r.status_code == 201, r.text
    return r.json()


def test_health_is_open_and_everything_else_needs_a_token(server):
    with server.client(token=None) as anonymous:
        assert anonymous.get("/api/health").json()["status"] == "ok"
        for path in ("/api/plans", "/api/rovers", "/api/terrains", "/api/plans/1/simulation"):
            r = anonymous.get(path)
            assert r.status_code == 401 and r.json()["error"]["code"] == "unauthenticated", path
    with server.client(token="not-a-token") as wrong:
        assert wrong.get("/api/plans").status_code == 401


def test_first_start_made_the_default_plan_on_the_synthetic_terrain(admin):
    plans = admin.get("/api/plans").json()
    assert plans[0]["name"] == "First drive" and plans[0]["rover"] == "m2020"
    terrain = admin.get(f"/api/terrains/{plans[0]['terrain_id']}").json()
    assert terrain["kind"] == "synthetic" and terrain["info"]["shape"] == [1000, 1000]


def test_rovers_are_served_with_their_geometry(admin):
    keys = [r["key"] for r in admin.get("/api/rovers").json()]
    assert keys == wits.rovers.names()
    assert admin.get("/api/rovers/msl").json()["wheel_radius"] == 0.25
    r = admin.get("/api/rovers/nope")  # a resource that does not exist: 404, as an unknown plan is
    assert r.status_code == 404 and (r.json()["error"]["code"], r.json()["error"]["field"]) == ("not_found", "key")
    assert "presets: m2020, msl" in r.json()["error"]["message"]


def test_heights_and_image(admin, plan):
    r = admin.get(f"/api/terrains/{plan['terrain_id']}/heights")
    rows, cols = map(int, r.headers["X-Shape"].split(","))
    z = np.frombuffer(r.content, dtype="<f4").reshape(rows, cols)
    terrain = wits.Terrain.synthetic(seed=3, size_m=40, cell_size=0.1)
    assert np.allclose(z, terrain.pyramid().coarsest(), equal_nan=True)
    full = admin.get(f"/api/terrains/{plan['terrain_id']}/heights", params={"level": 0})
    assert np.array_equal(np.frombuffer(full.content, "<f4").reshape(400, 400), terrain.z)
    img = admin.get(f"/api/terrains/{plan['terrain_id']}/image", params={"max_size": 256})
    assert img.headers["content-type"] == "image/png" and img.content[:8] == b"\x89PNG\r\n\x1a\n"
    levels = int(r.headers["X-Levels"])
    missing = admin.get(f"/api/terrains/{plan['terrain_id']}/heights", params={"level": levels})
    assert missing.status_code == 404, missing.text  # a level the pyramid does not have: no such resource
    assert missing.json()["error"]["field"] == "level" and f"0 to {levels - 1}" in missing.json()["error"]["message"]
    assert admin.get(f"/api/terrains/{plan['terrain_id']}/heights", params={"level": -1}).status_code == 422


def test_every_change_bumps_the_revision_and_a_stale_one_gets_409(admin, plan):
    pid, rev = plan["id"], plan["revision"]
    r = admin.post(f"/api/plans/{pid}/hazards", json={"x": 20, "y": 20, "radius": 1.5, "comment": "boulder"})
    assert r.status_code == 201 and r.json()["revision"] == rev + 1
    hazard = r.json()["hazard"]
    assert hazard["author"] == "admin" and hazard["z"] is not None  # the terrain height at the centre
    r = admin.put(f"/api/plans/{pid}/waypoints", json={"waypoints": [{"x": 5, "y": 5}, {"x": 35, "y": 30}]},
                  headers={"If-Match": f'"{rev + 1}"'})
    assert r.status_code == 200 and r.json()["revision"] == rev + 2
    assert r.json() == {"revision": rev + 2, "plan_id": pid, "waypoints": admin.get(f"/api/plans/{pid}/waypoints").json()[
        "waypoints"]}  # the written waypoints, as a read gives them
    stale = admin.put(f"/api/plans/{pid}/hazards/{hazard['id']}", headers={"If-Match": f'"{rev}"'},
                      json={"x": 21, "y": 20, "radius": 2.0})
    assert stale.status_code == 409
    assert stale.json()["error"]["current_revision"] == rev + 2
    assert admin.get(f"/api/plans/{pid}/hazards/{hazard['id']}").json()["radius"] == 1.5  # nothing overwritten
    missing = admin.put(f"/api/plans/{pid}/hazards/{hazard['id']}", json={"x": 21, "y": 20, "radius": 2.0})
    assert missing.status_code == 428 and missing.json()["error"]["field"] == "revision"
    ok = admin.put(f"/api/plans/{pid}/hazards/{hazard['id']}", json={"x": 21, "y": 20, "radius": 2.0,
                                                                     "revision": rev + 2})
    assert ok.status_code == 200 and ok.json()["revision"] == rev + 3
    gone = admin.request("DELETE", f"/api/plans/{pid}/hazards/{hazard['id']}", headers={"If-Match": str(rev + 3)})
    assert gone.status_code == 200 and admin.get(f"/api/plans/{pid}/hazards").json() == []
    assert admin.get(f"/api/plans/{pid}").json()["revision"] == rev + 4


def test_plan_simulation_equals_wits_simulate_and_is_cached_per_revision(admin, plan):
    pid = plan["id"]
    admin.post(f"/api/plans/{pid}/hazards", json={"x": 20, "y": 17, "radius": 1.0, "comment": "rock"})
    rev = admin.get(f"/api/plans/{pid}").json()["revision"]
    admin.put(f"/api/plans/{pid}/waypoints", json={"waypoints": [{"x": 5, "y": 15}, {"x": 35, "y": 18}],
                                                   "revision": rev})
    sim = admin.get(f"/api/plans/{pid}/simulation").json()
    terrain = wits.Terrain.synthetic(seed=3, size_m=40, cell_size=0.1)
    hz = admin.get(f"/api/plans/{pid}/hazards").json()[0]
    ref = wits.simulate(terrain, "m2020", [(5, 15), (35, 18)], [wits.Hazard(x=20, y=17, radius=1.0, z=hz["z"])],
                        step=0.05, safe_distance=1.0, collision_distance=0.3)
    assert sim["samples"]["hazard_class"] == ref.samples.hazard_class.tolist()
    assert [s["class"] for s in sim["segments"]] == [c for _, _, c in ref.segments]
    for got, (a, b, _) in zip(sim["segments"], ref.segments):
        assert (got["start_s"], got["end_s"]) == pytest.approx((a, b))
    np.testing.assert_allclose(np.array(sim["samples"]["pitch_deg"], dtype=float), ref.samples.pitch_deg, atol=1e-6)
    assert sim["revision"] == rev + 1 and admin.get(f"/api/plans/{pid}/simulation").json() == sim


def test_stateless_simulate_matches_the_library(admin, plan):
    body = {"terrain_id": plan["terrain_id"], "rover": "osr", "waypoints": [{"x": 5, "y": 5}, {"x": 12, "y": 9}],
            "hazards": [{"x": 8, "y": 7, "radius": 0.3}], "step": 0.02, "safe_distance": 0.5,
            "collision_distance": 0.1, "mode": "exact"}
    got = admin.post("/api/simulate", json=body).json()
    terrain = wits.Terrain.synthetic(seed=3, size_m=40, cell_size=0.1)
    ref = wits.simulate(terrain, "osr", [(5, 5), (12, 9)], [wits.Hazard(x=8, y=7, radius=0.3)], step=0.02,
                        safe_distance=0.5, collision_distance=0.1, mode="exact")
    assert got["samples"]["hazard_class"] == ref.samples.hazard_class.tolist()
    assert got["summary"]["length_m"] == pytest.approx(ref.summary["length_m"])


@pytest.mark.parametrize("method,path,kwargs,status,field", [
    ("post", "/api/plans/{pid}/hazards", {"content": b"{not json", "headers": {"content-type": "application/json"}},
     400, "body"),
    ("post", "/api/plans/{pid}/hazards", {"json": {"x": "east", "y": 1, "radius": 1}}, 422, "x"),
    ("post", "/api/plans/{pid}/hazards", {"json": {"x": 1, "y": 1, "radius": -1}}, 422, "radius"),
    ("post", "/api/plans/{pid}/hazards", {"content": b'{"x": NaN, "y": 1, "radius": 1}',
                                          "headers": {"content-type": "application/json"}}, 422, "x"),
    ("post", "/api/plans/{pid}/hazards", {"json": {"x": 900, "y": 1, "radius": 1}}, 422, "x"),
    ("put", "/api/plans/{pid}/waypoints", {"json": {"waypoints": [{"x": 5, "y": 5}, {"x": 500, "y": 5}],
                                                    "revision": 1}}, 422, "waypoints[1]"),
    ("get", "/api/plans/99999", {}, 404, "plan_id"),
    ("get", "/api/plans/{pid}/hazards/99999", {}, 404, "hazard_id"),
    ("get", "/api/terrains/99999", {}, 404, "terrain_id"),
    ("post", "/api/plans", {"json": {"name": "x", "terrain_id": 1, "settings": {"safe_distance": 0.1,
                                                                              "collision_distance": 0.5}}},
     422, "settings.safe_distance"),
    ("post", "/api/plans", {"json": {"name": "x", "terrain_id": 1, "rover": "curiosity2"}}, 422, "rover"),
    ("post", "/api/simulate", {"json": {"terrain_id": 1, "waypoints": [{"x": 1, "y": 1}]}}, 422, "waypoints"),
    ("patch", "/api/plans/{pid}", {"json": {"name": "renamed"}, "headers": {"If-Match": "abc"}}, 422, "If-Match"),
    # A job's caps name the field as the request spelled it, not with the kind pydantic puts before it.
    ("post", "/api/jobs", {"json": {"kind": "synthetic_terrain", "size_m": 2000, "cell_size": 0.2}}, 422, "cell_size"),
    ("post", "/api/jobs", {"json": {"kind": "synthetic_terrain", "size_m": 2500}}, 422, "size_m"),
    ("post", "/api/jobs", {"json": {"kind": "synthetic_terrain", "cell_size": 1}}, 422, "size_m"),
    ("post", "/api/jobs", {"json": {"kind": "detect", "plan_id": "{pid}", "step_m": -1}}, 422, "step_m"),
])
def test_bad_input_is_a_4xx_naming_the_field(admin, plan, method, path, kwargs, status, field):
    if kwargs.get("json", {}).get("plan_id") == "{pid}":
        kwargs = {**kwargs, "json": {**kwargs["json"], "plan_id": plan["id"]}}
    r = admin.request(method.upper(), path.format(pid=plan["id"]), **kwargs)
    assert r.status_code == status, r.text
    error = r.json()["error"]
    assert error["field"] == field and error["message"] and error["code"]
    assert "Traceback" not in r.text


def test_unknown_route_is_json_404(admin):
    r = admin.get("/api/nothing-here")
    assert r.status_code == 404 and r.json()["error"]["code"] == "not_found"


@pytest.fixture(scope="module")
def people(server, admin):
    tokens = {}
    for role in ("viewer", "scientist", "planner"):
        r = admin.post("/api/users", json={"username": f"{role}1", "password": "a long password", "role": role})
        assert r.status_code == 201, r.text
        tokens[role] = admin.post(f"/api/users/{role}1/tokens", json={"name": "test"}).json()["token"]
    return tokens


def test_each_role_gets_exactly_its_rights(server, people, plan):
    pid, tid = plan["id"], plan["terrain_id"]
    hazard = {"x": 10, "y": 10, "radius": 1}
    rights = [  # (method, path, json, the least role allowed)
        ("GET", f"/api/plans/{pid}", None, "viewer"),
        ("GET", f"/api/plans/{pid}/simulation", None, "viewer"),
        ("POST", f"/api/plans/{pid}/hazards", hazard, "scientist"),
        ("POST", "/api/plans", {"name": "p", "terrain_id": tid}, "planner"),
        ("POST", "/api/terrains/synthetic", {"seed": 1, "size_m": 10, "cell_size": 0.5}, "planner"),
        ("POST", "/api/users", {"username": "u", "password": "another long one", "role": "viewer"}, "admin"),
    ]
    order = ["viewer", "scientist", "planner", "admin"]
    for role in ("viewer", "scientist", "planner"):
        with server.client(people[role]) as c:
            assert c.get("/api/me").json() == {"username": f"{role}1", "role": role}
            for method, path, body, least in rights:
                r = c.request(method, path, json=body)
                allowed = order.index(role) >= order.index(least)
                assert (r.status_code < 400) == allowed, (role, method, path, r.status_code, r.text)
                if not allowed:
                    assert r.status_code == 403 and r.json()["error"]["code"] == "forbidden"


def test_tokens_are_stored_hashed_and_can_be_revoked(server, people):
    from sqlalchemy import create_engine, text

    engine = create_engine(server.database_url or f"sqlite:///{server_db(server)}")
    with engine.connect() as db:
        stored = [row[0] for row in db.execute(text("select token_hash from api_tokens"))]
    engine.dispose()
    assert people["viewer"] not in stored and all(len(h) == 64 for h in stored)
    with server.client(people["viewer"]) as c:
        token = c.post("/api/me/tokens", json={"name": "script"}).json()["token"]
        ident = c.get("/api/me/tokens").json()[-1]["id"]
    with server.client(token) as script:
        assert script.get("/api/plans").status_code == 200
        assert script.delete(f"/api/me/tokens/{ident}").status_code == 200
        assert script.get("/api/plans").status_code == 401


def server_db(server):
    import os

    return os.path.join(os.path.dirname(server.log.name), "wits.db")


def test_plan_exports_as_geojson_with_its_classified_spans(admin, plan):
    pid = plan["id"]
    admin.post(f"/api/plans/{pid}/hazards", json={"x": 20, "y": 21, "radius": 1.2, "comment": "crater rim"})
    rev = admin.get(f"/api/plans/{pid}").json()["revision"]
    admin.put(f"/api/plans/{pid}/waypoints", json={"waypoints": [{"x": 5, "y": 20}, {"x": 35, "y": 20}],
                                                   "revision": rev})
    r = admin.get(f"/api/plans/{pid}/export.geojson")
    assert r.headers["content-type"].startswith("application/geo+json")
    fc = r.json()
    kinds = [f["properties"]["kind"] for f in fc["features"]]
    assert kinds.count("hazard") == 1 and kinds.count("waypoint") == 2 and kinds.count("path") == 1
    spans = [f for f in fc["features"] if f["properties"]["kind"] == "span"]
    sim = admin.get(f"/api/plans/{pid}/simulation").json()
    assert [f["properties"]["class"] for f in spans] == [s["class"] for s in sim["segments"]]
    assert "collision" in [f["properties"]["class"] for f in spans]
    for f in spans:  # each span's line starts and ends where the span does, on the path (y = 20)
        xs = [c[0] for c in f["geometry"]["coordinates"]]
        assert xs[0] == pytest.approx(5 + f["properties"]["start_s"], abs=1e-3)
        assert xs[-1] == pytest.approx(5 + f["properties"]["end_s"], abs=1e-3)
    hazard = next(f for f in fc["features"] if f["properties"]["kind"] == "hazard")
    assert hazard["geometry"]["coordinates"] == [20, 21] and hazard["properties"]["comment"] == "crater rim"


def test_a_role_on_one_plan_adds_rights_there_only(server, admin, people, plan):
    other = admin.post("/api/plans", json={"name": "other", "terrain_id": plan["terrain_id"]}).json()
    hazard = {"x": 10, "y": 10, "radius": 1}
    with server.client(people["viewer"]) as viewer:
        assert viewer.post(f"/api/plans/{plan['id']}/hazards", json=hazard).status_code == 403
        assert admin.put(f"/api/plans/{plan['id']}/members/viewer1", json={"role": "scientist"}).status_code == 200
        assert viewer.post(f"/api/plans/{plan['id']}/hazards", json=hazard).status_code == 201
        assert viewer.post(f"/api/plans/{other['id']}/hazards", json=hazard).status_code == 403
        rev = viewer.get(f"/api/plans/{plan['id']}").json()["revision"]
        r = viewer.patch(f"/api/plans/{plan['id']}", json={"name": "mine now", "revision": rev})
        assert r.status_code == 403  # a scientist on the plan, not its planner
        assert viewer.put(f"/api/plans/{plan['id']}/members/viewer1", json={"role": "planner"}).status_code == 403
        assert admin.get(f"/api/plans/{plan['id']}/members").json() == [{"username": "viewer1", "role": "scientist"}]
        assert admin.request("DELETE", f"/api/plans/{plan['id']}/members/viewer1").status_code == 200
        assert viewer.post(f"/api/plans/{plan['id']}/hazards", json=hazard).status_code == 403


def test_timestamps_are_utc_with_their_zone(admin, plan):
    from datetime import datetime, timedelta, timezone

    created = datetime.fromisoformat(admin.get(f"/api/plans/{plan['id']}").json()["created_at"])
    assert created.tzinfo is not None and created.utcoffset() == timedelta(0)
    assert abs(datetime.now(timezone.utc) - created) < timedelta(minutes=10)


def test_the_schema_and_docs_need_a_login_too(server, admin):
    with server.client(token=None) as anonymous:
        assert anonymous.get("/api/openapi.json").status_code == 401
        assert anonymous.get("/api/docs").status_code == 401
    schema = admin.get("/api/openapi.json").json()
    assert "/api/plans/{plan_id}/hazards" in schema["paths"]
    assert "swagger" in admin.get("/api/docs").text.lower()


def test_deleting_a_plan_needs_its_revision_and_takes_its_hazards(admin, plan):
    pid = plan["id"]
    admin.post(f"/api/plans/{pid}/hazards", json={"x": 10, "y": 10, "radius": 1})
    assert admin.request("DELETE", f"/api/plans/{pid}").status_code == 428
    assert admin.request("DELETE", f"/api/plans/{pid}", headers={"If-Match": "1"}).status_code == 409
    rev = admin.get(f"/api/plans/{pid}").json()["revision"]
    assert admin.request("DELETE", f"/api/plans/{pid}", headers={"If-Match": str(rev)}).status_code == 200
    assert admin.get(f"/api/plans/{pid}").status_code == 404
    assert admin.get(f"/api/plans/{pid}/hazards").status_code == 404
