"""What the API fuzzing (tests/test_fuzz.py) found, one explicit case each, on SQLite and PostgreSQL.

Each was a 500, an answer the OpenAPI document did not describe, or input of the wrong type accepted.
"""
import pytest

from server import shared_server


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def admin(request):
    with shared_server(request).client() as c:
        yield c


@pytest.fixture(scope="module")
def plan(admin):
    terrain = admin.post("/api/terrains/synthetic", json={"seed": 2, "size_m": 20, "cell_size": 0.5}).json()
    r = admin.post("/api/plans", json={"name": "contract", "terrain_id": terrain["id"]})
    assert r.status_code == 201, r.text
    return r.json()


@pytest.mark.parametrize("method, path, allowed", [
    ("TRACE", "/api/plans", "GET, POST"),            # two routes on one path: Starlette named one
    ("GET", "/api/auth/login", "POST"),              # the web app mounted at / answered 404
    ("PATCH", "/api/plans/import", "POST"),          # was taken for plan id "import": a 422
    ("PUT", "/api/plans/1/hazards/import", "POST"),  # likewise hazard id "import"
    ("DELETE", "/api/plans/1/hazards", "GET, POST"),
])
def test_a_wrong_method_is_405_naming_every_allowed_one(admin, method, path, allowed):
    r = admin.request(method, path)
    assert r.status_code == 405, r.text
    assert r.headers["allow"] == allowed and r.json()["error"]["code"] == "method_not_allowed"


def test_an_id_that_is_not_a_number_names_nothing(admin):
    r = admin.get("/api/plans/null,null")  # was the web app's 405 with Allow: GET, HEAD
    assert r.status_code == 404 and r.json()["error"]["code"] == "not_found"


def test_if_match_takes_ascii_digits_only(admin, plan):
    # "²" is a digit to str.isdigit() and not to int(): a 500. Sent as its Latin-1 byte, as a header is.
    r = admin.patch(f"/api/plans/{plan['id']}", json={"name": "x"}, headers={"If-Match": b"\xb2"})
    assert r.status_code == 422 and r.json()["error"]["field"] == "If-Match", r.text


@pytest.mark.parametrize("method, path, kwargs, status, field", [
    ("get", "/api/plans/99999999999", {}, 404, "plan_id"),  # beyond 32 bits: PostgreSQL's "integer out of range"
    ("get", "/api/plans/{pid}/hazards/99999999999999999999999", {}, 404, "hazard_id"),  # SQLite's OverflowError
    ("get", "/api/terrains/99999999999999999999999", {}, 404, "terrain_id"),
    ("post", "/api/plans", {"json": {"name": "x", "terrain_id": 2**70}}, 404, "terrain_id"),
    ("delete", "/api/me/tokens/99999999999999999999999", {}, 404, "token_id"),
    ("patch", "/api/plans/{pid}", {"json": {"name": "x"}, "headers": {"If-Match": "9" * 30}}, 409, "revision"),
    ("patch", "/api/plans/{pid}", {"json": {"name": "x", "revision": 2**40}}, 409, "revision"),
])
def test_a_number_too_big_for_any_row_is_an_answer(admin, plan, method, path, kwargs, status, field):
    r = admin.request(method.upper(), path.format(pid=plan["id"]), **kwargs)
    assert r.status_code == status and r.json()["error"]["field"] == field, r.text


@pytest.mark.parametrize("method, path, kwargs, field", [
    ("post", "/api/plans/{pid}/hazards", {"json": {"x": 5, "y": 5, "radius": 1, "comment": "a\x00b"}}, "comment"),
    ("post", "/api/plans", {"json": {"name": "a\x00b", "terrain_id": 1}}, "name"),
    ("post", "/api/terrains/synthetic", {"json": {"name": "a\x00b", "size_m": 10, "cell_size": 0.5}}, "name"),
    ("post", "/api/me/tokens", {"json": {"name": "a\x00b"}}, "name"),
    ("post", "/api/auth/login", {"json": {"username": "a\x00b", "password": "x"}}, "username"),
    ("put", "/api/plans/{pid}/members/a%00b", {"json": {"role": "viewer"}}, "username"),
    ("post", "/api/plans/{pid}/hazards/import",  # past the JSON models: stored by the import's bulk insert
     {"files": {"file": ("h.csv", b"x,y,radius,comment\n5,5,1,ok\n6,6,1,bad\x00one\n", "text/csv")}}, "comment"),
])
def test_text_with_a_nul_is_refused_naming_the_field(admin, plan, method, path, kwargs, field):
    """PostgreSQL's text cannot hold a NUL (a 500); SQLite's can, but the same request gets the same answer."""
    revision = admin.get(f"/api/plans/{plan['id']}").json()["revision"]
    r = admin.request(method.upper(), path.format(pid=plan["id"]), headers={"If-Match": str(revision)}, **kwargs)
    assert r.status_code == 422 and r.json()["error"]["field"] == field, r.text
    assert admin.get(f"/api/plans/{plan['id']}").json()["revision"] == revision  # nothing half-written


@pytest.mark.parametrize("path, body, field", [
    ("/api/plans", {"name": "x", "terrain_id": True}, "terrain_id"),  # was plan on terrain 1
    ("/api/plans", {"name": "x", "terrain_id": "1"}, "terrain_id"),
    ("/api/terrains/synthetic", {"seed": False, "size_m": 10, "cell_size": 0.5}, "seed"),
    ("/api/terrains/synthetic", {"seed": 1, "size_m": "10", "cell_size": 0.5}, "size_m"),
])
def test_a_value_of_the_wrong_json_type_is_refused(admin, path, body, field):
    r = admin.post(path, json=body)
    assert r.status_code == 422 and r.json()["error"]["field"] == field, r.text


def test_the_document_describes_the_answers_sent(admin):
    doc = admin.get("/api/openapi.json").json()
    plans = doc["paths"]["/api/plans"]["post"]["responses"]
    # FastAPI's 422 said {"detail": [...]}; every 4xx is {"error": {...}}, and the 404 was not listed.
    assert plans["422"] == {"$ref": "#/components/responses/UnprocessableEntity"} and "404" in plans
    unprocessable = doc["components"]["responses"]["UnprocessableEntity"]
    assert unprocessable["content"]["application/json"]["schema"] == {"$ref": "#/components/schemas/ErrorOut"}
    assert "HTTPValidationError" not in doc["components"]["schemas"]
    assert set(doc["paths"]["/api/plans/{plan_id}"]["delete"]["responses"]) >= {"404", "409", "428"}
    assert doc["paths"]["/api/health"]["get"]["responses"].keys() == {"200", "503"}  # 503: starting
    geojson = doc["paths"]["/api/plans/{plan_id}/export.geojson"]["get"]["responses"]["200"]["content"]
    assert list(geojson) == ["application/geo+json"]  # what it sends; it said application/json
    if_match = next(p for p in doc["paths"]["/api/plans/{plan_id}"]["patch"]["parameters"] if p["in"] == "header")
    assert if_match["schema"]["type"] == "string" and "pattern" in if_match["schema"]  # not "string or null"


@pytest.mark.parametrize("body, field", [
    ({"size_m": 1863.11, "seed": 2147483647, "cell_size": 1.4254}, "size_m"),  # 92 s of generation before
    ({"size_m": 400, "cell_size": 0.05}, "cell_size"),                       # 8000 cells a side
])
def test_a_synthetic_terrain_beyond_one_requests_work_is_a_clear_422(admin, body, field):
    r = admin.post("/api/terrains/synthetic", json={"name": "contract.too-big", **body})
    assert r.status_code == 422, r.text
    error = r.json()["error"]
    assert error["code"] == "invalid_input" and error["field"] == field
    assert "500" in error["message"] or "4096" in error["message"]
    assert not [t for t in admin.get("/api/terrains").json() if t["name"] == "contract.too-big"]
