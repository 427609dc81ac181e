"""Terrain uploads: validated before they are recorded, size-limited, content-addressed."""
import os

import numpy as np
import pytest

import wits
from server import Server, user_on
from shared import DATA, need


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    s = Server(tmp_path_factory.mktemp("uploads"), WITS_MAX_UPLOAD_MB="2", WITS_MAX_JSON_KB="1024", WITS_DEMO_PLAN="0")
    yield s
    s.stop()


def test_a_dem_with_its_ortho_uploads_and_simulates(server):
    dem, ortho = need(DATA / "gale" / "gale_dem_1m.tif"), need(DATA / "gale" / "gale_ortho_0.5m.tif")
    with server.client() as c, open(dem, "rb") as d, open(ortho, "rb") as o:
        r = c.post("/api/terrains", data={"name": "Gale"}, files={"dem": ("gale.tif", d), "ortho": ("o.tif", o)})
        assert r.status_code == 201, r.text
        terrain = r.json()
        assert r.headers["location"] == f"/api/terrains/{terrain['id']}"
        assert terrain["kind"] == "upload" and terrain["info"]["body"] == "Mars"
        assert terrain["info"]["shape"] == [337, 348]
        img = c.get(f"/api/terrains/{terrain['id']}/image")
        assert img.status_code == 200 and img.content[:4] == b"\x89PNG"
        x0, y0, x1, y1 = terrain["info"]["bounds"]
        sim = c.post("/api/simulate", json={"terrain_id": terrain["id"], "step": 0.5, "waypoints": [
            {"x": x0 + 30, "y": y0 + 30}, {"x": x1 - 30, "y": y1 - 30}]})
        assert sim.status_code == 200
        ref = wits.simulate(wits.Terrain.open(dem), "m2020", [(x0 + 30, y0 + 30), (x1 - 30, y1 - 30)], step=0.5)
        assert sim.json()["samples"]["hazard_class"] == ref.samples.hazard_class.tolist()
        np.testing.assert_allclose(np.array(sim.json()["samples"]["pitch_deg"], float), ref.samples.pitch_deg,
                                   atol=1e-5)
    stored = os.listdir(os.path.join(os.path.dirname(server.log.name), "terrains"))
    assert len(stored) == 2 and all(len(name.split(".")[0]) == 64 for name in stored)  # sha256 names


def test_a_file_that_is_not_a_dem_is_refused_and_not_kept(server):
    with server.client() as c:
        before = len(c.get("/api/terrains").json())
        r = c.post("/api/terrains", data={"name": "junk"}, files={"dem": ("junk.tif", b"this is no raster")})
        assert r.status_code == 422 and r.json()["error"]["field"] == "dem"
        assert "junk.tif" in r.json()["error"]["message"]
        r = c.post("/api/terrains", data={"name": "junk"}, files={"dem": ("notes.txt", b"x")})
        assert r.status_code == 422 and r.json()["error"]["field"] == "dem"
        assert len(c.get("/api/terrains").json()) == before
    incoming = os.path.join(os.path.dirname(server.log.name), "incoming")
    assert os.listdir(incoming) == []


def test_an_oversize_upload_gets_413(server):
    with server.client() as c:
        r = c.post("/api/terrains", data={"name": "big"}, files={"dem": ("big.tif", os.urandom(3 * 1024 * 1024))})
        assert r.status_code == 413 and r.json()["error"]["code"] == "too_large"
        assert c.get("/api/health").status_code == 200


@pytest.mark.parametrize("path", ["/api/plans", "/api/simulate"])
def test_an_oversize_body_sent_chunked_gets_413(server, path):
    """Without a Content-Length the limit (a JSON route's: WITS_MAX_JSON_KB) is counted while the body
    arrives; the JSON route's body reader (FastAPI's) turned that into 400 "There was an error parsing the body"."""
    def chunks():
        for _ in range(3 * 16):
            yield b" " * 65536  # 3 MB of JSON whitespace, over the 1 MiB limit

    with server.client() as c:
        r = c.post(path, content=chunks(), headers={"Content-Type": "application/json"})
        assert "content-length" not in {k.lower() for k in r.request.headers}  # really chunked
        assert r.status_code == 413, r.text
        assert r.json()["error"] == {"code": "too_large", "field": "body",
                                     "message": "the request body is over the limit of 1,048,576 bytes"}
        assert c.get("/api/health").status_code == 200


def test_uploads_need_the_planner_role(server):
    with server.client() as admin:
        user_on(admin, "sci", "scientist", "long enough pw")
        token = admin.post("/api/users/sci/tokens", json={}).json()["token"]
    with server.client(token) as sci:
        r = sci.post("/api/terrains", data={"name": "x"}, files={"dem": ("x.tif", b"123")})
        assert r.status_code == 403
