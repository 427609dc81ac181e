"""Registering terrain files in place: ``wits terrain add`` (local and --url) and POST /api/terrains/register.

Real files (the shared Gale GeoTIFF, PDS3 and ISIS3 DEMs; orthos generated here in another CRS), a
real server on loopback, the real CLI in a subprocess; the database is read back with sqlite3.
"""
import os
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import rasterio
from rasterio.transform import from_origin
from rasterio.warp import Resampling, calculate_default_transform, reproject
from rasterio.windows import Window

from server import Server
from shared import DATA, need
from utm_dem import write_utm_dem
from wits import Terrain

GALE_ORTHO = DATA / "gale" / "gale_ortho_0.5m.tif"
DEMS = {"geotiff": DATA / "gale" / "gale_dem_1m.tif", "pds3": DATA / "formats" / "gale_dem_pds3.IMG",
        "isis3": DATA / "formats" / "gale_dem_isis3.cub"}
MARS_SINU = "+proj=sinu +lon_0=137.4 +R=3396190 +units=m +no_defs"  # not the DEMs' CRS


def wits(data, *args, roots):
    env = {**os.environ, "WITS_DATA_DIR": str(data), "WITS_TERRAIN_ROOTS": str(roots)}
    env.pop("WITS_DATABASE_URL", None)
    return subprocess.run([sys.executable, "-m", "wits.cli", "terrain", "add", *args], capture_output=True,
                          text=True, timeout=300, env=env)


def rows(data):
    db = Path(data) / "wits.db"
    if not db.exists():
        return []
    with sqlite3.connect(db) as con:
        return con.execute("select id, kind, status, version, error from terrains").fetchall()


def tiles(data):
    folder = Path(data) / "tiles"
    return sorted(p.name for p in folder.iterdir() if not p.name.endswith(".lock")) if folder.exists() else []


def reprojected_ortho(src_path, out, crs=MARS_SINU):
    """``src_path`` warped into ``crs``: the same ground, in another CRS."""
    with rasterio.open(src_path) as s:
        transform, w, h = calculate_default_transform(s.crs, crs, s.width, s.height, *s.bounds)
        img = np.zeros((s.count, h, w), s.dtypes[0])
        reproject(s.read(), img, src_transform=s.transform, src_crs=s.crs, dst_transform=transform, dst_crs=crs,
                  resampling=Resampling.bilinear)
        profile = dict(driver="GTiff", width=w, height=h, count=s.count, dtype=s.dtypes[0], crs=crs,
                       transform=transform)
    with rasterio.open(out, "w", **profile) as d:
        d.write(img)
    return out


@pytest.mark.parametrize("kind", sorted(DEMS))
def test_cli_registers_a_dem_with_an_ortho_in_another_crs(tmp_path, kind):
    dem = need(DEMS[kind])
    ortho = reprojected_ortho(need(GALE_ORTHO), tmp_path / "ortho_sinu.tif")
    data = tmp_path / "data"
    done = wits(data, str(dem), "--ortho", str(ortho), "--name", f"Gale {kind}", roots=f"{dem.parent}:{tmp_path}")
    assert done.returncode == 0, done.stderr
    [(tid, rkind, status, version, error)] = rows(data)
    assert (rkind, status, error) == ("file", "ready", None) and tiles(data) == [version]
    folder = data / "tiles" / version
    source = Terrain.open(dem)
    with rasterio.open(folder / "dem.tif") as ds:  # the DEM COG holds the DEM's own cells
        assert ds.shape == source.shape and ds.tags(ns="IMAGE_STRUCTURE")["LAYOUT"] == "COG"
        assert np.array_equal(ds.read(1, window=Window(10, 20, 200, 100)), source.z[20:120, 10:210], equal_nan=True)
    with rasterio.open(folder / "ortho.tif") as ds, rasterio.open(GALE_ORTHO) as orig:
        assert ds.crs == rasterio.crs.CRS.from_user_input(source.crs)  # warped back into the DEM's CRS
        # Mid-terrain, the warped-back ortho matches the original ortho (bilinear twice, JPEG once).
        x, y = (source.bounds[0] + source.bounds[2]) / 2, (source.bounds[1] + source.bounds[3]) / 2
        r, c = ds.index(x, y)
        ro, co = orig.index(x, y)
        got = ds.read(1, window=Window(c - 20, r - 20, 40, 40)).astype(float)
        want = orig.read(1, window=Window(co - 20, ro - 20, 40, 40)).astype(float)
        assert np.mean(np.abs(got - want)) < 12


@pytest.mark.parametrize("case", ["ortho off the DEM", "ortho without georeferencing", "unreadable DEM",
                                  "10^12-pixel header", "outside the roots"])
def test_cli_refuses_bad_input_with_exit_3_and_leaves_nothing(tmp_path, case):
    dem = write_utm_dem(tmp_path / "dem.tif")
    args, field = [dem], "ortho"
    bad = tmp_path / "bad.tif"
    if case == "ortho off the DEM":
        reprojected_ortho(dem, bad, "EPSG:32612")  # a real image, but its bounds moved 1000 km east
        with rasterio.open(bad, "r+") as ds:
            ds.transform = from_origin(ds.transform.c + 1e6, ds.transform.f, ds.transform.a, -ds.transform.e)
        args += ["--ortho", str(bad)]
    elif case == "ortho without georeferencing":
        with rasterio.open(bad, "w", driver="GTiff", width=8, height=8, count=1, dtype="uint8") as ds:
            ds.write(np.zeros((1, 8, 8), np.uint8))
        args += ["--ortho", str(bad)]
    elif case == "unreadable DEM":
        bad.write_bytes(b"\x00" * 1000)
        args, field = [str(bad)], "dem"
    elif case == "10^12-pixel header":
        with rasterio.open(bad, "w", driver="GTiff", width=1_000_000, height=1_000_000, count=1, dtype="uint8",
                           tiled=True, sparse_ok=True, BIGTIFF="YES", crs="EPSG:32611",
                           transform=from_origin(0, 0, 1, 1)):
            pass  # sparse: a few kB on disk, 10^12 pixels in the header
        args, field = [str(bad)], "dem"
    else:
        args, field = ["/etc/hostname"], "dem"
    data = tmp_path / "data"
    done = wits(data, *args, "--name", "bad", roots=tmp_path)
    assert done.returncode == 3, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"wits: {field}:"), done.stderr
    assert rows(data) == [] and tiles(data) == []


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    roots = tmp_path_factory.mktemp("roots")
    s = Server(tmp_path_factory.mktemp("register"), WITS_TERRAIN_ROOTS=str(roots))
    s.roots = roots
    yield s
    s.stop()


def wait_ready(admin, tid, timeout=120):
    deadline = time.monotonic() + timeout
    while True:
        body = admin.get(f"/api/terrains/{tid}").json()
        if body["status"] != "preparing" or time.monotonic() > deadline:
            return body
        assert 0 <= body["progress"] <= 1 and body["tiles"] is None
        time.sleep(0.3)


def test_register_answers_202_preparing_then_ready_with_tiles(server, admin):
    dem = write_utm_dem(server.roots / "dem.tif")
    ortho = reprojected_ortho(dem, server.roots / "ortho.tif", "EPSG:32612")
    r = admin.post("/api/terrains/register", json={"name": "reg", "dem": dem, "ortho": str(ortho)})
    assert r.status_code == 202, r.text
    body = r.json()
    assert body["status"] == "preparing" and body["kind"] == "file" and body["tiles"] is None
    assert body["params"]["dem"] == dem and "sources" not in body["params"]
    done = wait_ready(admin, body["id"])
    assert done["status"] == "ready" and done["progress"] == 1 and done["error"] is None
    t = done["tiles"]
    assert t["layers"] == ["ortho", "hillshade"] and t["formats"] == {"ortho": "jpg", "hillshade": "png"}
    assert t["tms"] == f"/api/terrains/{body['id']}/v/{body['version']}/tilematrixset"
    assert (server.data_dir / "tiles" / body["version"] / "meta.json").exists()


def test_register_refuses_bad_input_with_a_4xx_naming_it_and_records_nothing(server, admin):
    before = admin.get("/api/terrains").json()
    dem = write_utm_dem(server.roots / "dem2.tif")
    unref = server.roots / "unref.tif"
    with rasterio.open(unref, "w", driver="GTiff", width=8, height=8, count=1, dtype="uint8") as ds:
        ds.write(np.zeros((1, 8, 8), np.uint8))
    for body, field in (({"dem": "/etc/hostname"}, "dem"), ({"dem": str(server.roots / "missing.tif")}, "dem"),
                        ({"dem": dem, "ortho": str(unref)}, "ortho"), ({"dem": "relative.tif"}, "dem"),
                        ({"dem": dem, "copy": 1}, "copy"), ({"dem": dem, "copy": "yes"}, "copy")):
        r = admin.post("/api/terrains/register", json={"name": "bad", **body})
        assert 400 <= r.status_code < 500, r.text
        assert r.json()["error"]["field"] == field, r.text
        assert str(server.data_dir) not in r.text
    assert admin.get("/api/terrains").json() == before


def test_an_upload_is_prepared_in_the_background(server, admin):
    dem = Path(write_utm_dem(server.roots / "up.tif")).read_bytes()
    r = admin.post("/api/terrains", data={"name": "up"}, files={"dem": ("up.tif", dem)})
    assert r.status_code == 201 and r.json()["kind"] == "upload"
    assert r.json()["status"] in ("preparing", "ready")
    assert wait_ready(admin, r.json()["id"])["status"] == "ready"


def test_synthetic_terrains_are_ready_at_once(server, admin):
    r = admin.post("/api/terrains/synthetic", json={"name": "s", "size_m": 20, "cell_size": 0.1})
    assert r.status_code == 201 and r.json()["status"] == "ready" and r.json()["tiles"]["height_zoom"] == 0
    first = admin.get("/api/terrains").json()[0]  # the default plan's terrain, made at first start
    assert first["status"] == "ready" and len(first["version"]) == 16
