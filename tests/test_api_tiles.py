"""Tiles and point queries through a real server (docs/tiles.md): a synthetic terrain and the Gale upload."""
import sqlite3
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import morecantile
import numpy as np
import pytest
import rasterio
from rasterio.io import MemoryFile
from rasterio.windows import Window

import wits
import shared
from server import shared_server
from wits.terrain.prepare import read_meta
from wits.terrain.tiling import tile_matrix_set

GALE = shared.GALE
SYNTH = {"name": "tiles", "seed": 5, "size_m": 60.0, "cell_size": 0.1}  # 600² cells: zooms 0..2


@pytest.fixture(scope="module")
def server(request):
    return shared_server(request)


@pytest.fixture(scope="module")
def synthetic(admin):
    r = admin.post("/api/terrains/synthetic", json=SYNTH)
    assert r.status_code == 201, r.text
    record = r.json()
    assert record["status"] == "ready" and record["tiles"]["height_zoom"] == 2
    return record


@pytest.fixture(scope="module")
def gale(admin):
    with open(GALE / "gale_dem_1m.tif", "rb") as dem, open(GALE / "gale_ortho_0.5m.tif", "rb") as ortho:
        r = admin.post("/api/terrains", data={"name": "gale"}, files={"dem": dem, "ortho": ortho})
    assert r.status_code == 201, r.text
    tid, deadline = r.json()["id"], time.monotonic() + 120
    while (record := admin.get(f"/api/terrains/{tid}").json())["status"] == "preparing":
        assert time.monotonic() < deadline, "the upload was not prepared within 120 s"
        time.sleep(0.3)
    assert record["status"] == "ready", record
    return record


def url(record, template, **parts):
    return record["tiles"][template].format(**parts)


def decode(data):
    with MemoryFile(data) as mem, mem.open() as src:
        return src.read()


def test_the_tile_matrix_set_is_the_terrains(admin, synthetic):
    r = admin.get(synthetic["tiles"]["tms"])
    assert r.status_code == 200 and r.headers["content-type"].startswith("application/json")
    served = morecantile.TileMatrixSet.model_validate(r.json())
    info = synthetic["info"]
    expected = tile_matrix_set(info["bounds"], None, info["cell_size"][0])
    assert served.tileMatrices == expected.tileMatrices and served.rasterio_crs == expected.rasterio_crs
    assert (served.minzoom, served.maxzoom) == (synthetic["tiles"]["minzoom"], synthetic["tiles"]["maxzoom"])


def test_height_tiles_hold_the_dems_cells(admin, synthetic):
    z = wits.Terrain.synthetic(seed=SYNTH["seed"], size_m=SYNTH["size_m"], cell_size=SYNTH["cell_size"]).z
    r = admin.get(url(synthetic, "heights", z=2, x=1, y=0))
    assert r.status_code == 200 and r.headers["x-tile-samples"] == "258"
    tile = np.frombuffer(r.content, dtype="<f4").reshape(258, 258)
    np.testing.assert_array_equal(tile[1:, :], z[0:257, 255:513])  # the border too, west of the tile
    assert np.isnan(tile[0]).all()  # north of the DEM
    last = np.frombuffer(admin.get(url(synthetic, "heights", z=2, x=2, y=2)).content, dtype="<f4").reshape(258, 258)
    np.testing.assert_array_equal(last[:89, :89], z[511:, 511:])  # 600 - 511 = 89 cells, then nothing
    assert np.isnan(last[89:]).all() and np.isnan(last[:, 89:]).all()
    coarse = np.frombuffer(admin.get(url(synthetic, "heights", z=0, x=0, y=0)).content, dtype="<f4").reshape(258, 258)
    # Zoom 0 (0.4 m) is the 4× AVERAGE overview: each sample the mean of its 4 × 4 cells, 150 a side.
    np.testing.assert_allclose(coarse[1:151, 1:151], z.reshape(150, 4, 150, 4).mean(axis=(1, 3)), atol=1e-5)
    assert np.isnan(coarse[151:]).all() and np.isnan(coarse[:, 151:]).all()


def test_tiles_are_immutable_and_revalidated(admin, synthetic):
    path = url(synthetic, "image", layer="hillshade", z=1, x=0, y=0, format="png")
    r = admin.get(path)
    assert r.status_code == 200 and r.headers["content-type"] == "image/png"
    assert r.headers["cache-control"] == "private, max-age=31536000, immutable"
    assert decode(r.content).shape == (4, 256, 256)
    again = admin.get(path, headers={"If-None-Match": r.headers["etag"]})
    assert again.status_code == 304 and again.content == b"" and again.headers["etag"] == r.headers["etag"]
    other = admin.get(url(synthetic, "image", layer="hillshade", z=1, x=1, y=0, format="png"))
    assert other.headers["etag"] != r.headers["etag"]
    assert admin.get(synthetic["tiles"]["tms"], headers={"If-None-Match": '"x", ' + admin.get(
        synthetic["tiles"]["tms"]).headers["etag"]}).status_code == 304


@pytest.mark.parametrize("what,field", [
    ({"version": "0123456789abcdef"}, "version"), ({"version": "..%2E..%2Eetc"}, "version"),
    ({"z": 3}, "z"), ({"x": 4}, "x"), ({"y": -1}, "y"), ({"layer": "ortho"}, "layer"), ({"layer": "dem"}, "layer"),
    ({"format": "gif"}, "format"), ({"terrain": 999}, "terrain_id")])
def test_what_does_not_exist_is_a_json_404(admin, synthetic, what, field):
    p = {"terrain": synthetic["id"], "version": synthetic["version"], "layer": "hillshade", "z": 2, "x": 0, "y": 0,
         "format": "png", **what}
    r = admin.get("/api/terrains/{terrain}/v/{version}/{layer}/{z}/{x}/{y}.{format}".format(**p))
    assert r.status_code == 404 and r.json()["error"]["code"] == "not_found", r.text
    assert r.json()["error"].get("field") == field
    if what.get("layer") is None and what.get("format") is None:
        h = admin.get("/api/terrains/{terrain}/v/{version}/heights/{z}/{x}/{y}.f32".format(**p))
        assert h.status_code == 404 and h.json()["error"].get("field") == field


def test_a_terrain_not_ready_is_409(server, admin):
    record = admin.post("/api/terrains/synthetic", json={**SYNTH, "name": "later", "seed": 6}).json()
    db = sqlite3.connect(Path(server.data_dir) / "wits.db")
    try:  # as a terrain whose preparation is still running, or failed
        for status, error in (("preparing", None), ("failed", "dem: not a raster")):
            with db:
                db.execute("UPDATE terrains SET status = ?, error = ? WHERE id = ?", (status, error, record["id"]))
            for path in (record["tiles"]["tms"], url(record, "heights", z=0, x=0, y=0),
                         f"/api/terrains/{record['id']}/height?x=1&y=1"):
                r = admin.get(path)
                assert r.status_code == 409 and r.json()["error"]["code"] == "not_ready", r.text
            assert (error or status) in r.json()["error"]["message"]
    finally:
        db.close()


def test_point_queries_are_the_full_resolution_bilinear_height(admin, synthetic):
    terrain = wits.Terrain.synthetic(seed=SYNTH["seed"], size_m=SYNTH["size_m"], cell_size=SYNTH["cell_size"])
    west, _south, _east, north = synthetic["info"]["bounds"]
    x, y = west + 10.05, north - 20.05  # the centre of cell (row 200, col 100)
    one = admin.get(f"/api/terrains/{synthetic['id']}/height", params={"x": x, "y": y}).json()
    assert one == {"x": x, "y": y, "z": pytest.approx(float(terrain.z[200, 100]), abs=1e-6)}
    mid = admin.get(f"/api/terrains/{synthetic['id']}/height", params={"x": x + 0.05, "y": y}).json()["z"]
    assert mid == pytest.approx(float(terrain.z[200, 100] + terrain.z[200, 101]) / 2, abs=1e-6)
    off = admin.get(f"/api/terrains/{synthetic['id']}/height", params={"x": west - 5, "y": y}).json()
    assert off["z"] is None
    rng = np.random.default_rng(1)
    xs = rng.uniform(west - 1, west + 61, 100_000).tolist()
    ys = rng.uniform(north - 61, north + 1, 100_000).tolist()
    r = admin.post(f"/api/terrains/{synthetic['id']}/height", json={"x": xs, "y": ys})
    assert r.status_code == 200
    got = np.array([np.nan if v is None else v for v in r.json()["z"]])
    np.testing.assert_allclose(got, terrain.height(xs, ys), rtol=0, atol=1e-9)
    assert np.isnan(got).any() and np.isfinite(got).any()


@pytest.mark.parametrize("body,field", [({"x": [0.0] * 100_001, "y": [0.0] * 100_001}, "x"),
                                        ({"x": [0.0, 1.0], "y": [0.0]}, "y"), ({"x": [0.0]}, "y"),
                                        ({"x": ["1"], "y": [1.0]}, "x.0")])
def test_bad_point_queries_name_the_field(admin, synthetic, body, field):
    r = admin.post(f"/api/terrains/{synthetic['id']}/height", json=body)
    assert r.status_code == 422 and r.json()["error"]["field"] == field, r.text
    bad = admin.get(f"/api/terrains/{synthetic['id']}/height", params={"x": "nan", "y": 1})
    assert bad.status_code == 422 and bad.json()["error"]["field"] == "x"


def test_the_gale_ortho_tiles_are_its_prepared_cog(server, admin, gale):
    tiles = gale["tiles"]
    assert tiles["layers"] == ["ortho", "hillshade"] and (tiles["height_zoom"], tiles["maxzoom"]) == (1, 2)
    meta = read_meta(Path(server.data_dir) / "tiles" / gale["version"])
    r = admin.get(url(gale, "image", layer="ortho", z=2, x=1, y=1, format="png"))
    png = decode(r.content)
    with rasterio.open(meta["ortho"]) as src:  # 0.5 m pixels = zoom 2: the COG's own pixels
        ref = src.read(window=Window(256, 256, 256, 256), boundless=True, fill_value=0)[:3]
    valid = png[3] > 0
    assert valid[:674 - 256, :696 - 256].all() and not valid[674 - 256:].any() and not valid[:, 696 - 256:].any()
    np.testing.assert_array_equal(png[:3][:, valid], ref[:, valid])
    jpg = admin.get(url(gale, "image", layer="ortho", z=0, x=0, y=0, format=tiles["formats"]["ortho"]))
    assert jpg.headers["content-type"] == "image/jpeg" and decode(jpg.content).shape == (3, 256, 256)


def test_concurrent_tile_requests_agree(server, synthetic):
    paths = [url(synthetic, "heights", z=z, x=x, y=y) for z in (1, 2) for x in range(2 * z - 1 + (z == 2))
             for y in range(2)] * 4

    def get(path):
        with server.client() as c:
            return path, c.get(path).content

    with server.client() as c:
        serial = {p: c.get(p).content for p in set(paths)}
    with ThreadPoolExecutor(12) as ex:
        for path, data in ex.map(get, paths):
            assert data == serial[path]
