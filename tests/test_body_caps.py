"""Bodies bounded by what each route needs (issue 23), on every route of the running app's
/api/openapi.json, so a new route is covered: an over-cap JSON body is 413 before it is parsed (auth
routes 16 KiB, the others WITS_MAX_JSON_KB, set to 64 here), JSON nested 5000 deep is a 4xx naming
the body (was a 500 or a dropped connection), and only the multipart routes take the upload limit.
"""
import json

import httpx
import pytest

from server import Server

JSON_KB = 64
DEEP = b"[" * 5000 + b"]" * 5000
BOMB = b"[" + b"{}," * 40_000 + b"{}]"  # 120 KB that parse into 40,000 dicts


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    s = Server(tmp_path_factory.mktemp("caps"), WITS_MAX_JSON_KB=str(JSON_KB), WITS_MAX_UPLOAD_MB="4")
    yield s
    s.stop()


def operations(server, media: str):
    with server.client() as c:
        spec = c.get("/api/openapi.json").json()
    for path, ops in spec["paths"].items():
        for method, op in ops.items():
            if media in ((op.get("requestBody") or {}).get("content") or {}):
                yield method.upper(), path.replace("{", "").replace("}", "").replace("plan_id", "1") \
                    .replace("terrain_id", "1").replace("hazard_id", "1").replace("username", "admin")


def test_every_json_route_is_covered(server):
    routes = list(operations(server, "application/json"))
    assert len(routes) >= 20 and ("POST", "/api/auth/login") in routes and ("POST", "/api/simulate") in routes


def send(server, method, path, body, token=None):
    headers = {"Content-Type": "application/json"}
    if token:
        headers["Authorization"] = f"Bearer {token}"
    with httpx.Client(base_url=server.url, timeout=60) as c:
        return c.request(method, path, content=body, headers=headers)


def test_over_cap_json_is_413_on_every_json_route(server):
    for method, path in operations(server, "application/json"):
        cap = 16 * 1024 if path.startswith("/api/auth/") else JSON_KB * 1024
        if path == "/api/plans/import":
            continue  # a plan file: the import files' 50 MiB (below)
        r = send(server, method, path, b" " * (cap + 1) + b"{}")
        assert r.status_code == 413, (method, path, r.status_code, r.text)
        assert r.json()["error"] == {"code": "too_large", "field": "body",
                                     "message": f"the request body is over the limit of {cap:,} bytes"}
        if path.startswith("/api/auth/"):  # 120 KB of dicts, by nobody: refused unread
            assert send(server, method, path, BOMB).status_code == 413


def test_deep_json_is_a_4xx_naming_the_body_on_every_json_route(server):
    for method, path in operations(server, "application/json"):
        for token in (None, server.token):
            r = send(server, method, path, DEEP, token)
            if path == "/api/plans/import" and token is None:
                assert r.status_code == 401  # read only after authentication (the plan file's own check)
                continue
            assert r.status_code == 422, (method, path, r.status_code, r.text)
            error = r.json()["error"]
            assert error["code"] == "too_deep" and error["field"] == "body", (method, path, error)
    with httpx.Client(base_url=server.url, timeout=10) as c:
        assert c.get("/api/health").status_code == 200


def test_the_upload_limit_is_only_on_multipart_routes_and_imports_check_their_files(server):
    uploads = list(operations(server, "multipart/form-data"))
    assert ("POST", "/api/terrains") in uploads and len(uploads) >= 3
    with server.client() as c:
        plan = c.get("/api/plans").json()[0]
        # A 1 MiB body is over the JSON cap but under the upload limit: refused on a JSON route only.
        assert c.post("/api/simulate", content=b" " * 2**20, headers={"Content-Type": "application/json"}) \
            .status_code == 413
        r = c.post("/api/terrains", data={"name": "mid"}, files={"dem": ("mid.tif", b"\0" * 2**20)})
        assert r.status_code == 422, r.text  # read and opened (not a raster), not refused for its size
        deep = json.dumps({"type": "FeatureCollection", "features": []})[:-2] + "[" * 5000 + "]" * 5000 + "]}"
        r = c.post(f"/api/plans/{plan['id']}/hazards/import", files={"file": ("h.geojson", deep.encode())},
                   headers={"If-Match": f'"v{plan["revision"]}"'})
        assert r.status_code == 422 and r.json()["error"]["code"] == "too_deep", r.text
        assert r.json()["error"]["field"] == "file"
        plan_file = json.dumps({"format": "wits-plan", "hazards": json.loads("[" * 70 + "]" * 70)}).encode()
        r = c.post("/api/plans/import", content=plan_file, headers={"Content-Type": "application/json"})
        assert r.status_code == 422 and r.json()["error"]["code"] == "too_deep", r.text
