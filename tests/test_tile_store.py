"""WITS_TILE_STORE: prepared tiles and uploads in object storage, so replicas need no shared volume.

Against moto's S3 server on loopback (the ``s3`` fixture of test_s3, IAM keys enforced): two real
servers with separate data directories and one SQLite file; versions published by one are served by
the other; an incomplete version is not used; two replicas preparing one version at once; bad
values stop the start.
"""
from __future__ import annotations

import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import rasterio

from server import Server
from test_s3 import BUCKET, s3, write_dem, write_ortho_cog  # noqa: F401 - s3 is the fixture
from wits import InputError, Terrain
from wits.settings import Settings
from wits.terrain import published
from wits.terrain.prepare import prepare_terrain, read_meta
from wits.terrain.sources import gdal_env
from wits.terrain.tilestore import parse

TILES = "wits-tiles"
VERSION = "00000000feedf00d"


@pytest.fixture(scope="module")
def store(s3):
    env, _, client = s3
    client.create_bucket(Bucket=TILES)
    return env, client


@pytest.fixture
def aws(store, monkeypatch):
    env, _ = store
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    return env


def _wait_ready(c, tid: int) -> dict:
    deadline = time.monotonic() + 120
    while (t := c.get(f"/api/terrains/{tid}").json())["status"] == "preparing":
        assert time.monotonic() < deadline
        time.sleep(0.3)
    assert t["status"] == "ready", t
    return t


def _all_tiles(c, t: dict) -> dict:
    """Every tile of every layer and zoom (and the TileMatrixSet), by URL, as bytes."""
    tms = c.get(t["tiles"]["tms"]).json()
    urls = [t["tiles"]["tms"]]
    for m in tms["tileMatrices"]:
        for y in range(m["matrixHeight"]):
            for x in range(m["matrixWidth"]):
                urls.append(t["tiles"]["heights"].format(z=m["id"], x=x, y=y))
                urls += [t["tiles"]["image"].format(layer=layer, z=m["id"], x=x, y=y, format=fmt)
                         for layer, fmt in t["tiles"]["formats"].items()]
    out = {}
    for url in urls:
        r = c.get(url)
        assert r.status_code == 200, (url, r.text)
        out[url] = r.content
    return out


def _objects(client, version: str) -> dict:
    listed = client.list_objects_v2(Bucket=TILES, Prefix=f"replicas/{version}/").get("Contents", [])
    return {o["Key"].split("/", 2)[2]: o["LastModified"] for o in listed}


def test_a_second_replica_serves_what_the_first_prepared_without_a_shared_volume(store, tmp_path):
    env, client = store
    folder = tmp_path / "files"
    folder.mkdir()
    write_dem(folder / "up.tif", seed=5)
    write_ortho_cog(folder / "o.tif")
    common = dict(database_url=f"sqlite:///{tmp_path / 'shared.db'}", WITS_TILE_STORE=f"s3://{TILES}/replicas",
                  WITS_TERRAIN_ROOTS=f"s3://{BUCKET}/dem", **env)
    (tmp_path / "a").mkdir(), (tmp_path / "b").mkdir()
    first = Server(tmp_path / "a", **common)
    second = None
    try:
        second = Server(tmp_path / "b", **common)
        with first.client() as a, second.client() as b:
            registered = a.post("/api/terrains/register", json={"name": "remote", "dem": f"s3://{BUCKET}/dem/a.tif"})
            assert registered.status_code == 202, registered.text
            with open(folder / "up.tif", "rb") as d, open(folder / "o.tif", "rb") as o:
                uploaded = a.post("/api/terrains", data={"name": "upload"},
                                  files={"dem": ("up.tif", d), "ortho": ("o.tif", o)})
            assert uploaded.status_code == 201, uploaded.text
            ready = [_wait_ready(a, r.json()["id"]) for r in (registered, uploaded)]
            synthetic = a.get("/api/terrains").json()[0]  # the default terrain, prepared by A at first start
            assert synthetic["kind"] == "synthetic" and synthetic["status"] == "ready"
            for t in [*ready, synthetic]:
                before = _objects(client, t["version"])
                assert {"meta.json", "dem.tif", "hillshade.tif"} <= set(before)
                seen_by_b = b.get(f"/api/terrains/{t['id']}").json()
                assert seen_by_b["tiles"] == t["tiles"]
                from_b = _all_tiles(b, seen_by_b)  # B first: nothing of this version is on B's disk yet
                assert from_b == _all_tiles(a, t)  # equal byte for byte, so pixel for pixel
                assert _objects(client, t["version"]) == before  # B prepared nothing again
                local = tmp_path / "b" / "tiles" / t["version"]
                assert not list(local.glob("*.tif")) and not (local / "pyramid").exists()  # B's cache: meta.json
                assert read_meta(local)["dem"] == f"/vsis3/{TILES}/replicas/{t['version']}/dem.tif"
                assert not list((tmp_path / "a" / "tiles" / t["version"]).glob("*.tif"))  # A's scratch COGs dropped
            # A point query loads the terrain: B downloads the pyramid levels then, equal to A's.
            assert b.get(f"/api/terrains/{synthetic['id']}/height", params={"x": 10, "y": 10}).status_code == 200
            levels = sorted((tmp_path / "b" / "tiles" / synthetic["version"] / "pyramid").glob("level_*.npy"))
            assert levels and [p.name for p in levels] == sorted(
                p.name for p in (tmp_path / "a" / "tiles" / synthetic["version"] / "pyramid").glob("*.npy"))
            for p in levels:
                np.testing.assert_array_equal(np.load(p), np.load(tmp_path / "a" / "tiles" / synthetic["version"]
                                                                  / "pyramid" / p.name))
            up = ready[1]
            assert "ortho" in up["tiles"]["layers"] and "ortho.tif" in _objects(client, up["version"])
            assert not (tmp_path / "b" / "terrains").exists()  # B opens the upload from the store
            cells = Terrain.open(folder / "up.tif")
            xs = np.linspace(cells.bounds[0] + 0.3, cells.bounds[2] - 0.3, 50)
            ys = np.linspace(cells.bounds[1] + 0.3, cells.bounds[3] - 0.3, 50)
            answer = b.post(f"/api/terrains/{up['id']}/height", json={"x": xs.tolist(), "y": ys.tolist()})
            assert answer.status_code == 200, answer.text
            expected = [None if np.isnan(z) else float(z) for z in cells.height(xs, ys)]
            np.testing.assert_allclose(np.array(answer.json()["z"], float), np.array(expected, float),
                                       rtol=0, atol=1e-4, equal_nan=True)
            z = up["tiles"]["height_zoom"]
            samples = np.frombuffer(b.get(up["tiles"]["heights"].format(z=z, x=0, y=0)).content, "<f4")
            np.testing.assert_array_equal(samples.reshape(258, 258)[1:61, 1:81], cells.z)
    finally:
        first.stop()
        if second is not None:
            second.stop()


def _reference(tmp_path):
    terrain = Terrain.synthetic(seed=3, size_m=30.0, cell_size=0.1)
    local = prepare_terrain(terrain, tmp_path / "reference" / "tiles" / VERSION)
    with rasterio.open(local["dem"]) as ds:
        return terrain, ds.read(1)


def test_an_incomplete_version_in_the_store_is_not_used(aws, store, tmp_path):
    _, client = store
    terrain, expected = _reference(tmp_path)
    s = parse(f"s3://{TILES}/incomplete")
    for key in ("dem.tif", "hillshade.tif", "pyramid/level_1.npy"):  # what a replica killed mid-upload leaves
        client.put_object(Bucket=TILES, Key=f"incomplete/{VERSION}/{key}", Body=b"half a file")
    reader = tmp_path / "reader"
    published.configure(reader, s)
    with pytest.raises(Exception) as e:  # not fetched: the version is not there
        read_meta(published.local_prepared(reader, VERSION))
    assert getattr(e.value, "field", None) == "version" and not (reader / "tiles" / VERSION).exists()
    writer = tmp_path / "writer"
    published.configure(writer, s)
    meta = published.prepare_version(terrain, writer, VERSION)  # prepared, not taken from the store
    with rasterio.Env(**gdal_env(aws)), rasterio.open(meta["dem"]) as ds:
        assert meta["dem"].startswith("/vsis3/")
        np.testing.assert_array_equal(ds.read(1), expected)
    assert read_meta(published.local_prepared(reader, VERSION))["dem"] == meta["dem"]  # now complete


def test_two_replicas_preparing_one_version_at_once_leave_it_whole(aws, store, tmp_path):
    terrain, expected = _reference(tmp_path)
    s = parse(f"s3://{TILES}/race")
    dirs = [tmp_path / "one", tmp_path / "two"]
    results, errors = {}, []

    def run(d):
        try:
            published.configure(d, s)
            results[d] = published.prepare_version(Terrain.synthetic(seed=3, size_m=30.0, cell_size=0.1), d, VERSION)
        except Exception as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    threads = [threading.Thread(target=run, args=(d,)) for d in dirs]
    [t.start() for t in threads]
    [t.join(120) for t in threads]
    assert not errors and len(results) == 2
    with rasterio.Env(**gdal_env(aws)):
        for d in dirs:
            meta = read_meta(d / "tiles" / VERSION)
            with rasterio.open(meta["dem"]) as ds:
                np.testing.assert_array_equal(ds.read(1), expected)
            levels = [np.load(p) for p in meta["pyramid"]]
            np.testing.assert_array_equal(levels[0], terrain.pyramid().level(1))
    same = [{k: v for k, v in results[d].items() if k != "pyramid"} for d in dirs]
    assert same[0] == same[1]  # one version, the same COGs in the store for both


@pytest.mark.parametrize("value", ["/srv/tiles", "s3://", "s3://Bad_Bucket/x", "http://host/tiles",
                                   "s3://wits-tiles/a/../b", "s3://wits-tiles/a//b", "s3://user:pw@wits-tiles"])
def test_a_tile_store_that_is_not_s3_bucket_prefix_is_refused(value):
    with pytest.raises(InputError) as e:
        Settings.from_env({"WITS_TILE_STORE": value})
    assert e.value.field == "WITS_TILE_STORE"
    assert Settings.from_env({"WITS_TILE_STORE": " "}).tile_store is None
    assert Settings.from_env({"WITS_TILE_STORE": f"s3://{TILES}/p/"}).tile_store == f"s3://{TILES}/p/"


@pytest.mark.parametrize("value, change, why", [
    ("file:///srv/tiles", {}, "is not s3://bucket[/prefix]"),
    ("s3://no-such-tiles/p", {}, "no such bucket"),
    (f"s3://{TILES}/p", {"AWS_SECRET_ACCESS_KEY": "Wr0ngWr0ngWr0ngWr0ng"}, "access denied")])
def test_the_server_refuses_to_start_with_an_unusable_tile_store(store, tmp_path, value, change, why):
    env, _ = store
    child = {k: v for k, v in os.environ.items() if not k.startswith("AWS_")}
    child.update(env, WITS_DATA_DIR=str(tmp_path), WITS_PORT="1", WITS_TILE_STORE=value, **change)
    out = subprocess.run([sys.executable, "-m", "wits.cli", "serve"], env=child, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 3, out.stderr
    assert "wits: WITS_TILE_STORE: " in out.stderr and why in out.stderr, out.stderr
    assert "Wr0ng" not in out.stderr and env["AWS_SECRET_ACCESS_KEY"] not in out.stderr
