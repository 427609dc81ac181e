"""Every JSON answer of the API is a declared model, the client's classes are those models, and real
answers of a real server are what the models say (no key missing, none extra)."""
import json
import tempfile
import typing
from pathlib import Path

import pytest
from fastapi.routing import APIRoute
from websockets.sync.client import connect

import wits.client
from server import shared_server
from wits.accounts import schema as accounts
from wits.api import create_app
from wits.detect import Suggestion, Thresholds
from wits.plans import detection, payloads, repair, schema, simulation
from wits.terrains import schema as terrains
from wits.settings import Settings

# Non-JSON media types that are documented as such (files, images, binary heights).
JSON = "application/json"


@pytest.fixture(scope="module")
def app():
    with tempfile.TemporaryDirectory() as tmp:
        settings = Settings(data_dir=Path(tmp), database_url=f"sqlite:///{tmp}/schema.db")
        app = create_app(settings, announce=lambda _message: None)
        yield app
        app.state.engine.dispose()


def _resolve(doc: dict, schema: dict) -> dict:
    while "$ref" in schema:
        schema = doc["components"]["schemas"][schema["$ref"].rsplit("/", 1)[1]]
    return schema


def untyped(doc: dict, schema: dict | None) -> str | None:
    """Why a response schema is not a model (None when it is one, or a list of one)."""
    if not schema:
        return "no schema"
    if schema.get("type") == "array":
        return untyped(doc, schema.get("items"))
    if "$ref" not in schema:
        return f"not a named model: {json.dumps(schema)[:120]}"
    target = _resolve(doc, schema)
    if target.get("type") != "object" or not target.get("properties"):
        return f"{schema['$ref']} is a bare object"
    return None


def test_every_2xx_json_answer_in_the_openapi_document_is_a_named_model(app):
    doc = app.openapi()
    bad, checked = [], 0
    for path, operations in doc["paths"].items():
        for method, operation in operations.items():
            for status, response in operation["responses"].items():
                if not status.startswith("2"):
                    continue
                content = response.get("content")
                if content is None:
                    bad.append(f"{method.upper()} {path} {status}: no content documented")
                    continue
                if JSON in content:
                    checked += 1
                    why = untyped(doc, content[JSON].get("schema"))
                    if why:
                        bad.append(f"{method.upper()} {path} {status}: {why}")
    assert checked >= 40 and not bad, "\n".join(bad)


def test_if_match_is_required_exactly_on_the_deletes(app, admin, terrain):
    """A DELETE has no body for a revision: its If-Match is documented required, and the server answers
    428 without it; other writes may carry the revision in the body, so there it stays optional."""
    deletes = []
    for path, operations in app.openapi()["paths"].items():
        for method, operation in operations.items():
            for p in operation.get("parameters", []):
                if p["in"] == "header" and p["name"] == "if-match":
                    assert p["required"] == (method == "delete"), (method, path)
                    assert "428" in operation["responses"] and p.get("description"), (method, path)
                    if method == "delete":
                        deletes.append(path)
    assert sorted(deletes) == ["/api/plans/{plan_id}", "/api/plans/{plan_id}/hazards/{hazard_id}"]
    plan = admin.post("/api/plans", json={"name": "models.delete", "terrain_id": terrain["id"]}).json()
    hazard = admin.post(f"/api/plans/{plan['id']}/hazards", json={"x": 10, "y": 10, "radius": 1}).json()["hazard"]
    for path in (f"/api/plans/{plan['id']}/hazards/{hazard['id']}", f"/api/plans/{plan['id']}"):
        refused = admin.delete(path)
        assert refused.status_code == 428 and refused.json()["error"]["code"] == "revision_required", refused.text


def test_the_live_event_is_documented_as_a_component(app):
    assert untyped(app.openapi(), {"$ref": "#/components/schemas/PlanEvent"}) is None


def _routes(routes):
    for route in routes:
        if isinstance(route, APIRoute):
            yield route
        elif hasattr(route, "original_router"):  # an included router (FastAPI keeps them as they were given)
            yield from _routes(route.original_router.routes)


def _route(app, method: str, path: str) -> APIRoute:
    return next(r for r in _routes(app.routes) if r.path == path and method in r.methods)


CLIENT_MODELS = [  # (what the client calls it, the API route whose answer it is)
    ("User", "GET", "/api/me"), ("Token", "GET", "/api/me/tokens"), ("Member", "GET", "/api/plans/{plan_id}/members"),
    ("HazardWrite", "POST", "/api/plans/{plan_id}/hazards"), ("Waypoints", "GET", "/api/plans/{plan_id}/waypoints"),
    ("Detection", "POST", "/api/plans/{plan_id}/detect"), ("Proposal", "POST", "/api/plans/{plan_id}/repair"),
]


@pytest.mark.parametrize("name, method, path", CLIENT_MODELS)
def test_the_clients_models_are_the_apis_own_classes(app, name, method, path):
    answer = _route(app, method, path).response_model
    answer = typing.get_args(answer)[0] if typing.get_origin(answer) is list else answer
    assert getattr(wits.client, name) is answer


def test_the_clients_other_models_are_the_apis_too(app):
    assert wits.client.Event is payloads.PlanEvent and wits.client.Suggestion is Suggestion
    assert wits.client.Detection.model_fields["thresholds"].annotation is Thresholds
    # The numpy view of a simulation is checked against the API's model before it is built.
    assert wits.client.models.SimulationPayload is simulation.Simulation
    assert _route(app, "GET", "/api/plans/{plan_id}/simulation").response_model is simulation.Simulation


# -- real answers of a real server -------------------------------------------------------------------


@pytest.fixture(scope="module")
def server(request):
    """The worker's shared server: this module makes its own terrain, plans, users and tokens."""
    return shared_server(request)


@pytest.fixture(scope="module")
def terrain(admin):
    return admin.post("/api/terrains/synthetic", json={"seed": 3, "size_m": 40, "cell_size": 0.1}).json()


@pytest.fixture
def plan(admin, terrain):
    """A fresh plan with a rock and a route around a corner past it."""
    plan = admin.post("/api/plans", json={"name": "models", "terrain_id": terrain["id"]}).json()
    admin.post(f"/api/plans/{plan['id']}/hazards", json={"x": 20, "y": 21, "radius": 1, "comment": "rock"})
    route = [{"x": 5, "y": 20}, {"x": 35, "y": 20}, {"x": 35, "y": 8}]
    admin.put(f"/api/plans/{plan['id']}/waypoints", json={"waypoints": route, "revision": plan["revision"] + 1})
    return admin.get(f"/api/plans/{plan['id']}").json()


def same(model, body):
    """``body`` validates against ``model`` and is exactly what the model dumps again (no key lost or added)."""
    parsed = model.model_validate(body)
    assert parsed.model_dump(mode="json", exclude_unset=True) == body
    return parsed


def test_write_answers_are_their_models(admin, plan):
    pid = plan["id"]
    added = same(payloads.HazardWrite, admin.post(f"/api/plans/{pid}/hazards",
                                                  json={"x": 20, "y": 21, "radius": 1, "comment": "rock"}).json())
    hazard, revision = added
    moved = same(payloads.HazardWrite, admin.put(f"/api/plans/{pid}/hazards/{hazard.id}",
                                                 json={"x": 21, "y": 21, "radius": 1, "revision": revision}).json())
    route = {"waypoints": [{"x": 5, "y": 20}, {"x": 30, "y": 25}], "revision": moved.revision}
    change = same(schema.Change, admin.put(f"/api/plans/{pid}/waypoints", json=route).json())
    same(payloads.Waypoints, admin.get(f"/api/plans/{pid}/waypoints").json())
    extra = admin.post(f"/api/plans/{pid}/hazards", json={"x": 10, "y": 30, "radius": 0.5}).json()
    gone = same(payloads.Deleted, admin.delete(f"/api/plans/{pid}/hazards/{extra['hazard']['id']}",
                                               headers={"If-Match": str(extra["revision"])}).json())
    assert gone.revision == change.revision + 2


def test_the_simulations_are_their_model(admin, plan):
    body = admin.get(f"/api/plans/{plan['id']}/simulation").json()
    sim = same(simulation.Simulation, body)
    assert sim.samples is not None and len(sim.samples.s) == sim.summary.samples
    assert {g.class_ for g in sim.segments} >= {"safe", "risky"} and sim.turns and sim.revision == plan["revision"]
    stateless = admin.post("/api/simulate", json={"terrain_id": plan["terrain_id"],
                                                  "waypoints": [{"x": 5, "y": 20}, {"x": 35, "y": 20}]}).json()
    assert "revision" not in stateless and same(simulation.Simulation, stateless).summary.worst_class == "safe"
    fresh = admin.post("/api/plans", json={"name": "empty", "terrain_id": plan["terrain_id"]}).json()
    empty = same(simulation.Simulation, admin.get(f"/api/plans/{fresh['id']}/simulation").json())
    assert empty.samples is None and "two waypoints" in empty.message


def test_suggestions_and_proposals_are_their_models(admin, plan):
    found = same(detection.DetectOut, admin.post(f"/api/plans/{plan['id']}/detect", json={}).json())
    assert found.suggestions and isinstance(found.suggestions[0], Suggestion)
    proposal = same(repair.Proposal, admin.post(f"/api/plans/{plan['id']}/repair", json={}).json())
    assert proposal.ok and proposal.summary.worst_class == "safe"


def test_sessions_users_and_tokens_are_their_models(server, admin):
    same(accounts.User, admin.post("/api/users", json={"username": "models.mia", "password": "0123456789ab",
                                                       "role": "scientist"}).json())
    same(accounts.IssuedToken, admin.post("/api/users/models.mia/tokens", json={"name": "x"}).json())
    same(accounts.NewToken, admin.post("/api/me/tokens", json={"name": "models-token"}).json())
    tokens = [same(accounts.Token, t) for t in admin.get("/api/me/tokens").json()]
    mine = next(t for t in tokens if t.name == "models-token" and not t.revoked)
    same(accounts.Revoked, admin.delete(f"/api/me/tokens/{mine.id}").json())
    with server.client(token=None) as browser:
        login = same(accounts.Session, browser.post("/api/auth/login", json={"username": "models.mia",
                                                                             "password": "0123456789ab"}).json())
        assert same(accounts.Session, browser.get("/api/auth/session").json()) == login
        same(accounts.LoggedOut, browser.post("/api/auth/logout", headers={"X-CSRF-Token": login.csrf_token}).json())
    assert same(accounts.Session, admin.get("/api/auth/session").json()).csrf_token is None  # a token, no session


def test_members_and_plan_deletes_are_their_models(admin, plan):
    admin.post("/api/users", json={"username": "models.ned", "password": "0123456789ab", "role": "viewer"})
    same(payloads.Member, admin.put(f"/api/plans/{plan['id']}/members/models.ned", json={"role": "planner"}).json())
    assert [same(payloads.Member, m) for m in admin.get(f"/api/plans/{plan['id']}/members").json()]
    same(payloads.MemberRemoved, admin.delete(f"/api/plans/{plan['id']}/members/models.ned").json())
    doomed = admin.post("/api/plans", json={"name": "doomed", "terrain_id": plan["terrain_id"]}).json()
    same(payloads.PlanDeleted, admin.delete(f"/api/plans/{doomed['id']}",
                                            headers={"If-Match": str(doomed["revision"])}).json())


def test_live_events_are_their_model(server, admin, plan):
    url = server.url.replace("http", "ws") + f"/api/plans/{plan['id']}/events?after=0"
    with connect(url, additional_headers={"Authorization": f"Bearer {server.token}"}, open_timeout=10) as ws:
        events = [same(payloads.PlanEvent, json.loads(ws.recv(timeout=5))) for _ in range(3)]
    assert [e.kind for e in events] == ["plan_created", "hazard_added", "waypoints_set"]


def test_the_tile_matrix_set_is_its_model(admin, plan):
    terrain = admin.get(f"/api/terrains/{plan['terrain_id']}").json()
    body = admin.get(terrain["tiles"]["tms"]).json()
    assert terrains.TileMatrixSet.model_validate(body).tileMatrices[0].tileWidth == 256


def strict_json(response):
    """The body parsed as standard JSON: ``Infinity`` or ``NaN`` fail, as they do in a browser's JSON.parse."""
    def refuse(constant):
        raise AssertionError(f"not JSON: {constant} in {response.request.url.path}")
    return json.loads(response.text, parse_constant=refuse)


def test_a_turn_without_any_hazard_is_standard_json(admin, terrain):
    """Its margin is +inf in the engine; the answer said ``Infinity``, and the web app showed no simulation."""
    plan = admin.post("/api/plans", json={"name": "models.no-hazards", "terrain_id": terrain["id"]}).json()
    route = [{"x": 5, "y": 20}, {"x": 35, "y": 20}, {"x": 35, "y": 8}]
    admin.put(f"/api/plans/{plan['id']}/waypoints", json={"waypoints": route}, headers={"If-Match": str(plan["revision"])})
    for _ in range(2):  # computed, then from the cache
        body = strict_json(admin.get(f"/api/plans/{plan['id']}/simulation"))
        assert body["turns"] and body["turns"][0]["margin_m"] is None
    stateless = strict_json(admin.post("/api/simulate", json={"terrain_id": terrain["id"], "waypoints": route}))
    assert stateless["turns"][0]["margin_m"] is None


def test_the_distance_rule_names_the_safe_distance_everywhere(admin, terrain):
    """SimulateIn is built on PlanSettings; its 422 said ``field: "body"`` for the rule over two fields."""
    route = [{"x": 5, "y": 20}, {"x": 35, "y": 20}]
    cases = [("/api/simulate", {"terrain_id": terrain["id"], "waypoints": route, "safe_distance": 0.3,
                                "collision_distance": 0.3}, "safe_distance"),
             ("/api/plans", {"name": "models.bad", "terrain_id": terrain["id"],
                             "settings": {"safe_distance": 0.2, "collision_distance": 0.5}}, "settings.safe_distance")]
    for path, payload, field in cases:
        answer = admin.post(path, json=payload)
        assert answer.status_code == 422, answer.text
        error = answer.json()["error"]
        assert (error["code"], error["field"]) == ("invalid_input", field)
        assert "greater than collision_distance" in error["message"]


def test_a_taken_user_name_is_refused_and_the_account_kept(server, admin):
    first = {"username": "models.taken", "password": "0123456789ab", "role": "viewer"}
    assert admin.post("/api/users", json=first).status_code == 201
    again = admin.post("/api/users", json={**first, "password": "another password", "role": "planner"})
    assert again.status_code == 409, again.text
    assert (again.json()["error"]["code"], again.json()["error"]["field"]) == ("exists", "username")
    with server.client(token=None) as browser:
        login = browser.post("/api/auth/login", json={"username": "models.taken", "password": "0123456789ab"})
        assert login.status_code == 200 and login.json()["role"] == "viewer"


def test_a_hazard_off_the_terrain_names_the_coordinate_that_is_off(admin, terrain):
    plan = admin.post("/api/plans", json={"name": "models.off", "terrain_id": terrain["id"]}).json()
    for point, field in (({"x": 20, "y": 900}, "y"), ({"x": -5, "y": 20}, "x"), ({"x": 900, "y": 900}, "x")):
        answer = admin.post(f"/api/plans/{plan['id']}/hazards", json={**point, "radius": 1})
        assert answer.status_code == 422 and answer.json()["error"]["field"] == field, answer.text
    assert admin.get(f"/api/plans/{plan['id']}/hazards").json() == []


def test_integer_fields_take_integral_numbers_and_refuse_the_rest(admin, terrain):
    """JSON Schema's "integer" includes 3.0 (and encoders that write every number as a double send it);
    a fraction, a numeric string or a boolean stays refused, naming the field."""
    made = admin.post("/api/plans", json={"name": "models.integral", "terrain_id": float(terrain["id"])})
    assert made.status_code == 201, made.text
    assert made.json()["terrain_id"] == terrain["id"]
    plan = made.json()
    added = admin.post(f"/api/plans/{plan['id']}/hazards",
                       json={"x": 20, "y": 20, "radius": 1, "revision": float(plan["revision"])})
    assert added.status_code == 201 and added.json()["revision"] == plan["revision"] + 1, added.text
    synthetic = admin.post("/api/terrains/synthetic", json={"seed": 7.0, "size_m": 10, "cell_size": 0.5})
    assert synthetic.status_code == 201, synthetic.text
    for bad in (terrain["id"] + 0.5, str(terrain["id"]), True):
        refused = admin.post("/api/plans", json={"name": "models.integral.bad", "terrain_id": bad})
        assert refused.status_code == 422 and refused.json()["error"]["field"] == "terrain_id", (bad, refused.text)


def test_creations_answer_201_with_the_location_of_what_they_made(app, admin, terrain):
    """Location names the new resource; reading it back gives what the creation answered. Tokens have no
    resource to read (documented): the others all have the header documented."""
    documented = {(m, p) for p, ops in app.openapi()["paths"].items() for m, o in ops.items()
                  if "Location" in o["responses"].get("201", {}).get("headers", {})}
    assert documented == {("post", "/api/plans"), ("post", "/api/plans/import"), ("post", "/api/plans/{plan_id}/hazards"),
                          ("post", "/api/terrains"), ("post", "/api/terrains/synthetic"), ("post", "/api/users"),
                          ("post", "/api/plans/{plan_id}/drives"),  # read back with its columns too
                          ("post", "/api/plans/{plan_id}/drives/{drive_id}/continue")}  # tests/test_api_calibration.py
    made = admin.post("/api/plans", json={"name": "models.located", "terrain_id": terrain["id"]})
    assert made.status_code == 201 and made.headers["location"] == f"/api/plans/{made.json()['id']}"
    assert admin.get(made.headers["location"]).json() == made.json()
    added = admin.post(f"{made.headers['location']}/hazards", json={"x": 12, "y": 14, "radius": 1})
    assert added.status_code == 201
    assert admin.get(added.headers["location"]).json() == added.json()["hazard"]
    synthetic = admin.post("/api/terrains/synthetic", json={"name": "models.located", "seed": 5, "size_m": 10,
                                                           "cell_size": 0.5})
    assert synthetic.status_code == 201 and admin.get(synthetic.headers["location"]).json() == synthetic.json()
    exported = admin.get(f"{made.headers['location']}/export/plan.json").content
    imported = admin.post("/api/plans/import", content=exported, headers={"Content-Type": "application/json"})
    assert imported.status_code == 201, imported.text
    assert admin.get(imported.headers["location"]).json() == imported.json()


def test_versioned_reads_answer_a_version_as_etag_that_if_match_takes_back(admin, terrain):
    plan = admin.post("/api/plans", json={"name": "models.etag", "terrain_id": terrain["id"]}).json()
    hazard = admin.post(f"/api/plans/{plan['id']}/hazards", json={"x": 10, "y": 12, "radius": 1}).json()["hazard"]
    revision = plan["revision"] + 1
    assert hazard["version"] == revision
    tags = {f"/api/plans/{plan['id']}": revision, f"/api/plans/{plan['id']}/hazards": revision,
            f"/api/plans/{plan['id']}/state": revision,
            f"/api/plans/{plan['id']}/hazards/{hazard['id']}": hazard["version"],
            f"/api/plans/{plan['id']}/waypoints": plan["waypoints_version"]}  # untouched since the plan was made
    for path, version in tags.items():
        assert admin.get(path).headers["etag"] == f'"v{version}"', path
    tag = admin.get(f"/api/plans/{plan['id']}/hazards/{hazard['id']}").headers["etag"]
    changed = admin.put(f"/api/plans/{plan['id']}/hazards/{hazard['id']}", json={"x": 11, "y": 12, "radius": 2},
                        headers={"If-Match": tag})
    assert changed.status_code == 200 and changed.json()["revision"] == revision + 1, changed.text
    assert changed.json()["hazard"]["version"] == revision + 1
    stale = admin.delete(f"/api/plans/{plan['id']}/hazards/{hazard['id']}", headers={"If-Match": tag})
    error = stale.json()["error"]
    assert stale.status_code == 409 and error["code"] == "edit_conflict", stale.text
    assert error["current_revision"] == revision + 1 and error["current_version"] == revision + 1
    assert error["current"] == changed.json()["hazard"] and error["changed_by"] == "admin"
