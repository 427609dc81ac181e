"""Every route x every kind of caller -> the exact status, on a real server, with valid requests.

Columns (tests/authz_world.py): none, viewer, scientist, planner, admin, outsider (a global viewer
who is a planner on another plan only), member (a global viewer who is a scientist on this plan).
Each row builds a request that would succeed for an allowed caller, so the status is the
authorization's answer, not the validation's. A route without a row fails the coverage test.
docs/security.md has the same matrix in prose.
"""
from pathlib import Path

import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from authz_world import COLUMNS, PASSWORD, PATH, World
from server import Server

A = "/api/plans/{plan_id}"
WAYPOINTS = [{"x": x, "y": y} for x, y in PATH]
WAYPOINTS_CSV = "x,y\n" + "".join(f"{x},{y}\n" for x, y in PATH)


def plan_a(w, _who):
    return {"plan_id": w.plan}, {}


def fresh_plan(w, _who):
    plan = w.new_plan(w.unique("to delete "))
    return {"plan_id": plan}, {"headers": {"If-Match": f'"{w.revision(plan)}"'}}


def revised(body_of):
    """Plan A, with a body (JSON, or multipart form + files) based on its current revision."""
    def build(w, _who):
        return {"plan_id": w.plan}, body_of(w, w.revision(w.plan))
    return build


def admins_job(w, _who):
    """A job of the admin's: only its owner and admins see it (others get 404, as for what does not exist)."""
    r = w.admin.post("/api/jobs", json={"kind": "synthetic_terrain", "size_m": 5, "cell_size": 0.5})
    assert r.status_code == 202, r.text
    return {"job_id": r.json()["id"]}, {}


def fresh_hazard(w, _who):
    hazard, revision = w.new_hazard()
    return {"plan_id": w.plan, "hazard_id": hazard}, {"headers": {"If-Match": f'"{revision}"'}}


def kept_hazard(body_of=lambda w, rev: {}):
    def build(w, _who):
        return {"plan_id": w.plan, "hazard_id": w.hazard}, body_of(w, w.revision(w.plan))
    return build


DRIVE_CSV = "t_s,x,y,heading_deg\n0,5,5,90\n0.1,5.01,5,90\n"


def new_drive(w, _who):
    """Plan A, a telemetry CSV to store as a drive."""
    return {"plan_id": w.plan}, {"content": DRIVE_CSV, "headers": {"Content-Type": "text/csv"}}


def fresh_drive(w, _who):
    """A drive of plan A stored by the admin."""
    r = w.admin.post(f"/api/plans/{w.plan}/drives", content=DRIVE_CSV, headers={"Content-Type": "text/csv"})
    assert r.status_code == 201, r.text
    return {"plan_id": w.plan, "drive_id": r.json()["id"]}, {}


def routed_drive(w, _who):
    """A new plan with a route (the member a scientist on it) and a drive of it: what a comparison and a
    continuation read."""
    plan = w.new_plan(w.unique("driven "))
    w.admin.put(f"/api/plans/{plan}/waypoints", json={"waypoints": WAYPOINTS},
                headers={"If-Match": f'"{w.revision(plan)}"'}).raise_for_status()
    r = w.admin.post(f"/api/plans/{plan}/drives", content=DRIVE_CSV, headers={"Content-Type": "text/csv"})
    assert r.status_code == 201, r.text
    return {"plan_id": plan, "drive_id": r.json()["id"]}, {}


def status_plan(approved: bool, send: bool = False):
    """A new plan (the member a scientist on it, as on plan A) at revision 1: to approve; approved by the
    admin, to withdraw (no body) or to send."""
    def build(w, _who):
        plan = w.new_plan(w.unique("status "))
        if approved:
            w._ok(w.admin.post(f"/api/plans/{plan}/approval", json={"revision": 1}))
        return {"plan_id": plan}, {"json": {"revision": 1}} if send or not approved else {}
    return build


def bystander(body):
    def build(w, _who):
        w.admin.put(f"/api/plans/{w.plan}/members/bystander", json={"role": "viewer"})
        return {"plan_id": w.plan, "username": "bystander"}, body
    return build


def registered(w, _who):
    """A DEM under the server's default terrain root ({WITS_DATA_DIR}/import), registered in place."""
    dem = Path(w.server.data_dir) / "import" / "matrix.tif"
    if not dem.exists():
        dem.parent.mkdir(exist_ok=True)
        dem.write_bytes(w.dem)
    return {}, {"json": {"name": w.unique("registered"), "dem": str(dem)}}


def terrain(query=None):
    return lambda w, _who: ({"terrain_id": w.terrain}, {"params": query} if query else {})


def tile(**parts):
    """The matrix terrain's tiles under its content version (zoom 0 is always inside the matrix)."""
    def build(w, _who):
        version = w.admin.get(f"/api/terrains/{w.terrain}").json()["version"]
        return {"terrain_id": w.terrain, "version": version, "z": 0, "x": 0, "y": 0, **parts}, {}
    return build


def body(**kwargs):
    return lambda w, _who: ({}, kwargs)


def own_password(w, who):
    """The caller's own password change: set to a known one by the admin first, then back to PASSWORD."""
    if who != "none":
        w.admin.patch(f"/api/users/{who}", json={"password": "a temporary password"}).raise_for_status()
    return {}, {"json": {"current_password": "a temporary password", "new_password": PASSWORD}}


def own_token(w, who):
    return {"token_id": w.token_of("viewer" if who == "none" else who)}, {}


# (method, path): (statuses for COLUMNS, how to build the request). Written out by hand from
# docs/service.md's roles: viewer reads; scientist + hazards, waypoints, detect, repair; planner +
# plans, members, terrains; admin + users; a plan role counts on that plan only.
MATRIX = {
    ("GET", "/api/health"):                       ("200 200 200 200 200 200 200", body()),
    ("POST", "/api/auth/login"):                  ("200 200 200 200 200 200 200",
                                                   body(json={"username": "loginuser", "password": PASSWORD})),
    ("POST", "/api/auth/logout"):                 ("200 200 200 200 200 200 200", body()),
    ("GET", "/api/auth/session"):                 ("401 200 200 200 200 200 200", body()),
    ("GET", "/api/me"):                           ("401 200 200 200 200 200 200", body()),
    ("GET", "/api/me/tokens"):                    ("401 200 200 200 200 200 200", body()),
    ("POST", "/api/me/tokens"):                   ("401 201 201 201 201 201 201", body(json={"name": "script"})),
    ("DELETE", "/api/me/tokens/{token_id}"):      ("401 200 200 200 200 200 200", own_token),
    ("POST", "/api/users"):                       ("401 403 403 403 201 403 403",
                                                   lambda w, _: ({}, {"json": {"username": w.unique("new"),
                                                                               "password": PASSWORD,
                                                                               "role": "viewer"}})),
    ("GET", "/api/users"):                        ("401 403 403 403 200 403 403", body()),
    ("GET", "/api/users/{username}"):             ("401 403 403 403 200 403 403",
                                                   lambda w, _: ({"username": "bystander"}, {})),
    ("PATCH", "/api/users/{username}"):           ("401 403 403 403 200 403 403",
                                                   lambda w, _: ({"username": "bystander"}, {"json": {"disabled": False}})),
    ("POST", "/api/me/password"):                 ("401 200 200 200 200 200 200", own_password),
    ("POST", "/api/users/{username}/tokens"):     ("401 403 403 403 201 403 403",
                                                   lambda w, _: ({"username": "bystander"}, {"json": {}})),
    ("GET", "/api/rovers"):                       ("401 200 200 200 200 200 200", body()),
    ("GET", "/api/rovers/{key}"):                 ("401 200 200 200 200 200 200",
                                                   lambda w, _: ({"key": "m2020"}, {})),
    ("GET", "/api/terrains"):                     ("401 200 200 200 200 200 200", body()),
    ("POST", "/api/terrains"):                    ("401 403 403 201 201 403 403",
                                                   lambda w, _: ({}, {"data": {"name": "uploaded"},
                                                                      "files": {"dem": ("dem.tif", w.dem)}})),
    ("POST", "/api/terrains/register"):           ("401 403 403 403 202 403 403", registered),
    ("POST", "/api/terrains/synthetic"):          ("401 403 403 201 201 403 403",
                                                   body(json={"name": "s", "size_m": 10, "cell_size": 0.5})),
    ("GET", "/api/terrains/{terrain_id}"):        ("401 200 200 200 200 200 200", terrain()),
    ("GET", "/api/terrains/{terrain_id}/heights"): ("401 200 200 200 200 200 200", terrain()),
    ("GET", "/api/terrains/{terrain_id}/image"):  ("401 200 200 200 200 200 200", terrain({"max_size": 64})),
    ("GET", "/api/terrains/{terrain_id}/height"): ("401 200 200 200 200 200 200", terrain({"x": 1, "y": 1})),
    ("POST", "/api/terrains/{terrain_id}/height"): ("401 200 200 200 200 200 200",
                                                    lambda w, _: ({"terrain_id": w.terrain},
                                                                  {"json": {"x": [1.0], "y": [1.0]}})),
    ("GET", "/api/terrains/{terrain_id}/v/{version}/tilematrixset"): ("401 200 200 200 200 200 200", tile()),
    ("GET", "/api/terrains/{terrain_id}/v/{version}/heights/{z}/{x}/{y}.f32"): ("401 200 200 200 200 200 200",
                                                                               tile()),
    ("GET", "/api/terrains/{terrain_id}/v/{version}/{layer}/{z}/{x}/{y}.{format}"): (
        "401 200 200 200 200 200 200", tile(layer="hillshade", format="png")),
    ("POST", "/api/simulate"):                    ("401 200 200 200 200 200 200",
                                                   lambda w, _: ({}, {"json": {"terrain_id": w.terrain,
                                                                               "waypoints": WAYPOINTS}})),
    ("GET", "/api/plans"):                        ("401 200 200 200 200 200 200", body()),
    ("POST", "/api/plans"):                       ("401 403 403 201 201 403 403",
                                                   lambda w, _: ({}, {"json": {"name": "new",
                                                                               "terrain_id": w.terrain}})),
    ("POST", "/api/plans/import"):                ("401 403 403 201 201 403 403",
                                                   lambda w, _: ({}, {"content": w.plan_file, "headers": {
                                                       "Content-Type": "application/json"}})),
    ("GET", A):                                   ("401 200 200 200 200 200 200", plan_a),
    ("PATCH", A):                                 ("401 403 403 200 200 403 403",
                                                   revised(lambda w, rev: {"json": {"name": "A", "revision": rev}})),
    ("DELETE", A):                                ("401 403 403 200 200 403 403", fresh_plan),
    ("GET", A + "/waypoints"):                    ("401 200 200 200 200 200 200", plan_a),
    ("GET", A + "/state"):                        ("401 200 200 200 200 200 200", plan_a),
    ("PUT", A + "/waypoints"):                    ("401 403 200 200 200 403 200",
                                                   revised(lambda w, rev: {"json": {"waypoints": WAYPOINTS,
                                                                                    "revision": rev}})),
    ("PUT", A + "/waypoints/import"):             ("401 403 200 200 200 403 200",
                                                   revised(lambda w, rev: {"data": {"revision": str(rev)}, "files": {
                                                       "file": ("w.csv", WAYPOINTS_CSV, "text/csv")}})),
    ("GET", A + "/hazards"):                      ("401 200 200 200 200 200 200", plan_a),
    ("POST", A + "/hazards"):                     ("401 403 201 201 201 403 201",
                                                   revised(lambda w, rev: {"json": {"x": 35, "y": 8, "radius": 0.5}})),
    ("POST", A + "/hazards/import"):              ("401 403 200 200 200 403 200",
                                                   revised(lambda w, rev: {"data": {"revision": str(rev)}, "files": {
                                                       "file": ("h.csv", "x,y,radius\n36,4,0.4\n", "text/csv")}})),
    ("GET", A + "/hazards/{hazard_id}"):          ("401 200 200 200 200 200 200", kept_hazard()),
    ("PUT", A + "/hazards/{hazard_id}"):          ("401 403 200 200 200 403 200",
                                                   kept_hazard(lambda w, rev: {"json": {"x": 30, "y": 30, "radius": 1,
                                                                                        "revision": rev}})),
    ("DELETE", A + "/hazards/{hazard_id}"):       ("401 403 200 200 200 403 200", fresh_hazard),
    ("GET", A + "/members"):                      ("401 200 200 200 200 200 200", plan_a),
    ("PUT", A + "/members/{username}"):           ("401 403 403 200 200 403 403", bystander({"json": {"role": "viewer"}})),
    ("DELETE", A + "/members/{username}"):        ("401 403 403 200 200 403 403", bystander({})),
    ("GET", A + "/simulation"):                   ("401 200 200 200 200 200 200", plan_a),
    ("GET", A + "/export.geojson"):               ("401 200 200 200 200 200 200", plan_a),
    ("GET", A + "/sequence"):                     ("401 200 200 200 200 200 200", plan_a),
    ("GET", A + "/export/{name}"):                ("401 200 200 200 200 200 200",
                                                   lambda w, _: ({"plan_id": w.plan, "name": "plan.json"}, {})),
    ("POST", A + "/detect"):                      ("401 403 200 200 200 403 200", plan_a),
    ("POST", A + "/repair"):                      ("401 403 200 200 200 403 200",
                                                   lambda w, _: ({"plan_id": w.plan}, {"json": {"keep_waypoints": False}})),
    ("GET", A + "/history"):                      ("401 200 200 200 200 200 200", plan_a),
    ("GET", A + "/revisions/{revision}"):         ("401 200 200 200 200 200 200",
                                                   lambda w, _: ({"plan_id": w.plan, "revision": 1}, {})),
    ("POST", A + "/restore"):                     ("401 403 403 200 200 403 403",
                                                   revised(lambda w, rev: {"json": {"from_revision": 1},
                                                                           "headers": {"If-Match": f'"{rev}"'}})),
    ("GET", A + "/status"):                       ("401 200 200 200 200 200 200", plan_a),
    ("POST", A + "/approval"):                    ("401 403 403 200 200 403 403", status_plan(approved=False)),
    ("DELETE", A + "/approval"):                  ("401 403 403 200 200 403 403", status_plan(approved=True)),
    ("POST", A + "/send"):                        ("401 403 403 202 202 403 403", status_plan(True, send=True)),
    ("GET", A + "/drives"):                       ("401 200 200 200 200 200 200", plan_a),
    ("POST", A + "/drives"):                      ("401 403 201 201 201 403 201", new_drive),
    ("GET", A + "/drives/{drive_id}"):            ("401 200 200 200 200 200 200", fresh_drive),
    ("DELETE", A + "/drives/{drive_id}"):         ("401 403 200 200 200 403 200", fresh_drive),
    ("GET", A + "/drives/{drive_id}/comparison"): ("401 200 200 200 200 200 200", routed_drive),
    ("POST", A + "/drives/{drive_id}/continue"):  ("401 403 403 201 201 403 403",
                                                   lambda w, who: (routed_drive(w, who)[0], {"json": {}})),
    ("GET", A + "/slip"):                         ("401 200 200 200 200 200 200", plan_a),
    ("GET", A + "/prediction"):                   ("401 200 200 200 200 200 200",
                                                   lambda w, who: ({"plan_id": routed_drive(w, who)[0]["plan_id"]}, {})),
    ("GET", "/api/terrains/{terrain_id}/traverse"): ("401 200 200 200 200 200 200", terrain()),
    ("GET", "/api/jobs"):                         ("401 200 200 200 200 200 200", body()),
    ("POST", "/api/jobs"):                        ("401 403 403 202 202 403 403",
                                                   body(json={"kind": "synthetic_terrain", "size_m": 5,
                                                              "cell_size": 0.5})),
    ("GET", "/api/jobs/{job_id}"):                ("401 404 404 404 200 404 404", admins_job),
    ("DELETE", "/api/jobs/{job_id}"):             ("401 404 404 404 200 404 404", admins_job),
    # Not in the OpenAPI document, but routes all the same:
    ("GET", "/api/openapi.json"):                 ("401 200 200 200 200 200 200", body()),
    ("GET", "/api/docs"):                         ("401 200 200 200 200 200 200", body()),
    # A refused socket is accepted and closed at once, its close code 4000 + the HTTP status.
    ("WEBSOCKET", A + "/events"):                 ("4401 open open open open open open", plan_a),
}
ERROR_CODES = {401: "unauthenticated", 403: "forbidden"}


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    server = Server(tmp_path_factory.mktemp("authz"), WITS_JOBS_PER_USER="1000")  # every cell submits jobs
    w = World(server, tmp_path_factory.mktemp("authz-files"))
    yield w
    w.close()
    server.stop()


def test_every_route_of_the_app_has_a_row(world, tmp_path):
    from fastapi.routing import APIRoute, APIWebSocketRoute, iter_route_contexts

    from wits.api import create_app
    from wits.settings import Settings

    schema = world.admin.get("/api/openapi.json").json()
    documented = {(method.upper(), path) for path, ops in schema["paths"].items() for method in ops}
    app = create_app(Settings(data_dir=tmp_path, database_url=f"sqlite:///{tmp_path / 'w.db'}"), lambda *_: None)
    contexts = list(iter_route_contexts(app.routes))  # included routers, flattened as the app serves them
    # path_format: the path as documented, without converters ("{plan_id:int}" -> "{plan_id}")
    routes = {(m, c.path_format) for c in contexts if isinstance(c.original_route, APIRoute)
              for m in c.methods - {"HEAD"}}
    routes |= {("WEBSOCKET", c.path_format) for c in contexts if isinstance(c.original_route, APIWebSocketRoute)}
    assert documented <= routes
    assert sorted(routes - set(MATRIX)) == [], "routes without a row in the authorization matrix"
    assert sorted(set(MATRIX) - routes) == [], "rows for routes that do not exist"


def socket_status(world, path, who) -> str:
    url = world.server.url.replace("http", "ws") + path
    headers = {} if who == "none" else {"Authorization": f"Bearer {world.tokens[who]}"}
    try:
        with connect(url, additional_headers=headers, open_timeout=10) as ws:
            try:
                ws.recv(timeout=0.3)
            except TimeoutError:
                return "open"
            return "open"
    except InvalidStatus as exc:  # refused before the handshake completes
        return str(exc.response.status_code)
    except Exception as exc:  # closed right after accepting: the close code says why
        code = getattr(getattr(exc, "rcvd", None), "code", None)
        return str(code) if code else repr(exc)


@pytest.mark.parametrize("route", list(MATRIX), ids=[f"{m} {p}" for m, p in MATRIX])
def test_each_caller_gets_exactly_the_expected_status(world, route):
    method, template = route
    expected, build = MATRIX[route]
    got = {}
    for who, want in zip(COLUMNS, expected.split()):
        path_params, kwargs = build(world, who)
        path = template.format(**path_params)
        if method == "WEBSOCKET":
            got[who] = socket_status(world, path, who)
            continue
        with world.client(who) as client:
            r = client.request(method, path, **kwargs)
        got[who] = str(r.status_code)
        if r.status_code in ERROR_CODES and got[who] == want:
            assert r.json()["error"]["code"] == ERROR_CODES[r.status_code], (who, r.text)
        elif got[who] != want:
            got[who] += f" ({r.text[:200]})"
    assert got == dict(zip(COLUMNS, expected.split()))


def test_another_plans_hazard_is_not_reachable_through_a_plan_one_may_edit(world):
    """member is a scientist on plan A; plan B's hazard through plan A's URL is not found, and not touched."""
    with world.server.client() as admin:
        r = admin.post(f"/api/plans/{world.other_plan}/hazards", json={"x": 10, "y": 30, "radius": 1, "comment": "B"})
        hazard, before = r.json()["hazard"], r.json()["revision"]
    revision = world.revision(world.plan)
    with world.client("member") as member:
        through_a = f"/api/plans/{world.plan}/hazards/{hazard['id']}"
        assert member.get(through_a).status_code == 404
        assert member.put(through_a, json={"x": 1, "y": 1, "radius": 9, "revision": revision}).status_code == 404
        assert member.delete(through_a, headers={"If-Match": f'"{revision}"'}).status_code == 404
        assert member.delete(f"/api/plans/{world.other_plan}/hazards/{hazard['id']}",
                             headers={"If-Match": f'"{before}"'}).status_code == 403
    assert world.revision(world.plan) == revision and world.revision(world.other_plan) == before
    assert world.admin.get(f"/api/plans/{world.other_plan}/hazards/{hazard['id']}").json() == hazard
