"""Terrain files in S3-compatible object storage, against moto's S3 server on loopback.

The server is started by the test, with IAM authentication enforced once the fixtures are in
place (so wrong credentials are really refused). Files are real GeoTIFFs uploaded with boto3,
read back by rasterio through GDAL's /vsis3/.
"""
from __future__ import annotations

import json
import urllib.request

import numpy as np
import pytest
import rasterio
from affine import Affine

from server import free_port
from wits import InputError, TerrainError
from wits.terrain import Terrain
from wits.terrain.sources import gdal_env, resolve, roots_from_env

boto3 = pytest.importorskip("boto3")
moto_server = pytest.importorskip("moto.server")

BUCKET = "mars-dems"
CRS = "EPSG:32633"


def _reset_auth(endpoint: str, count: str) -> None:
    # moto's own switch: after `count` more requests every request must be signed by an IAM key.
    req = urllib.request.Request(endpoint + "/moto-api/reset-auth", data=count.encode(), method="POST",
                                 headers={"Content-Type": "text/plain"})
    urllib.request.urlopen(req, timeout=10).read()


def write_dem(path, rows=60, cols=80, seed=0) -> np.ndarray:
    z = np.random.default_rng(seed).normal(0, 2, (rows, cols)).cumsum(axis=1).astype("float32")
    z[5, 7] = -9999.0  # nodata
    with rasterio.open(path, "w", driver="GTiff", width=cols, height=rows, count=1, dtype="float32",
                       crs=CRS, transform=Affine(0.5, 0, 1000, 0, -0.5, 2000), nodata=-9999.0) as ds:
        ds.write(z, 1)
    return z


def write_ortho_cog(path) -> None:
    rgb = np.random.default_rng(1).integers(0, 255, (3, 240, 320), dtype=np.uint8)
    with rasterio.open(path, "w", driver="COG", width=320, height=240, count=3, dtype="uint8", crs=CRS,
                       transform=Affine(0.125, 0, 1000, 0, -0.125, 2000), blocksize=256) as ds:
        ds.write(rgb)


@pytest.fixture(scope="module")
def s3(tmp_path_factory):
    """(env, local folder): a moto S3 server with one bucket holding dem/a.tif and ortho/o.tif."""
    port = free_port()
    srv = moto_server.ThreadedMotoServer(ip_address="127.0.0.1", port=port, verbose=False)
    srv.start()
    endpoint = f"http://127.0.0.1:{port}"
    try:
        # moto keeps its accounts in the process, not in the server: a module using this fixture
        # after another would find the other's user and bucket, so every server starts empty.
        urllib.request.urlopen(urllib.request.Request(endpoint + "/moto-api/reset", method="POST"),
                               timeout=10).read()
        anon = dict(endpoint_url=endpoint, region_name="us-east-1", aws_access_key_id="setup",
                    aws_secret_access_key="setup")
        iam = boto3.client("iam", **anon)
        iam.create_user(UserName="wits")
        iam.put_user_policy(UserName="wits", PolicyName="s3", PolicyDocument=json.dumps(
            {"Version": "2012-10-17", "Statement": [{"Effect": "Allow", "Action": "s3:*", "Resource": "*"}]}))
        key = iam.create_access_key(UserName="wits")["AccessKey"]
        env = {"AWS_ACCESS_KEY_ID": key["AccessKeyId"], "AWS_SECRET_ACCESS_KEY": key["SecretAccessKey"],
               "AWS_REGION": "us-east-1", "AWS_ENDPOINT_URL": endpoint}
        client = boto3.client("s3", endpoint_url=endpoint, region_name="us-east-1",
                              aws_access_key_id=env["AWS_ACCESS_KEY_ID"],
                              aws_secret_access_key=env["AWS_SECRET_ACCESS_KEY"])
        client.create_bucket(Bucket=BUCKET)
        folder = tmp_path_factory.mktemp("s3-files")
        write_dem(folder / "a.tif")
        write_ortho_cog(folder / "o.tif")
        client.upload_file(str(folder / "a.tif"), BUCKET, "dem/a.tif")
        client.upload_file(str(folder / "o.tif"), BUCKET, "ortho/o.tif")
        _reset_auth(endpoint, "0")
        yield env, folder, client
    finally:
        _reset_auth(endpoint, "inf")
        srv.stop()


def test_a_dem_read_through_vsis3_has_the_local_heights(s3, tmp_path):
    env, folder, _ = s3
    local = Terrain.open(folder / "a.tif")
    with rasterio.Env(**gdal_env(env)):
        remote = Terrain.open(f"/vsis3/{BUCKET}/dem/a.tif")
        mapped = Terrain.open(f"/vsis3/{BUCKET}/dem/a.tif", memory_map=True, cache_dir=tmp_path)
    np.testing.assert_array_equal(remote.z, local.z)  # NaN where the nodata cell was, in both
    assert np.isnan(remote.z[5, 7])
    np.testing.assert_array_equal(np.asarray(mapped.z), local.z)
    assert remote.bounds == local.bounds and remote.crs == local.crs
    assert remote.metadata["source"] == "a.tif"


def test_a_replaced_object_gets_a_new_dem_cache(s3, tmp_path):
    env, folder, client = s3
    write_dem(folder / "b1.tif", seed=1)
    write_dem(folder / "b2.tif", seed=2)
    client.upload_file(str(folder / "b1.tif"), BUCKET, "dem/b.tif")
    with rasterio.Env(**gdal_env(env)):
        first = np.array(Terrain.open(f"/vsis3/{BUCKET}/dem/b.tif", memory_map=True, cache_dir=tmp_path).z)
        client.upload_file(str(folder / "b2.tif"), BUCKET, "dem/b.tif")
        second = np.array(Terrain.open(f"/vsis3/{BUCKET}/dem/b.tif", memory_map=True, cache_dir=tmp_path).z)
    np.testing.assert_array_equal(first, Terrain.open(folder / "b1.tif").z)
    np.testing.assert_array_equal(second, Terrain.open(folder / "b2.tif").z)
    assert len(list((tmp_path / "dem").glob("*.f32"))) == 2  # keyed by the ETag, not the name


def test_an_ortho_cog_in_s3_drapes_as_the_local_one(s3):
    env, folder, _ = s3
    local = Terrain.open(folder / "a.tif", ortho=folder / "o.tif")
    with rasterio.Env(**gdal_env(env)):
        remote = Terrain.open(f"/vsis3/{BUCKET}/dem/a.tif", ortho=f"/vsis3/{BUCKET}/ortho/o.tif")
        image = remote.overhead_image()
    np.testing.assert_array_equal(image, local.overhead_image())
    assert image[..., 3].max() == 255


def test_resolve_accepts_objects_under_an_s3_root_only(s3):
    env, _, _ = s3
    roots = roots_from_env({"WITS_TERRAIN_ROOTS": f"/nonexistent:s3://{BUCKET}/dem"})
    src = resolve(f"s3://{BUCKET}/dem/a.tif", roots, "dem", env=env)
    assert (src.kind, src.gdal_path, src.name) == ("s3", f"/vsis3/{BUCKET}/dem/a.tif", "a.tif")
    assert src.size == (s3[1] / "a.tif").stat().st_size and src.etag
    with pytest.raises(InputError) as e:  # same bucket, outside the prefix: never asked for
        resolve(f"s3://{BUCKET}/ortho/o.tif", roots, "ortho", env=env)
    assert e.value.field == "ortho" and "outside the terrain roots" in e.value.message
    with pytest.raises(InputError):
        resolve("s3://another-bucket/dem/a.tif", roots, "dem", env=env)
    whole = roots_from_env({"WITS_TERRAIN_ROOTS": f"s3://{BUCKET}"})
    assert resolve(f"s3://{BUCKET}/ortho/o.tif", whole, "ortho", env=env).name == "o.tif"


@pytest.mark.parametrize("uri, why", [(f"s3://{BUCKET}/dem/missing.tif", "no such object"),
                                      ("s3://no-such-bucket/dem/a.tif", "no such")])
def test_a_missing_object_is_refused_naming_the_field(s3, uri, why):
    env, _, _ = s3
    roots = roots_from_env({"WITS_TERRAIN_ROOTS": f"s3://{BUCKET}:s3://no-such-bucket"})
    with pytest.raises(TerrainError) as e:
        resolve(uri, roots, "ortho", env=env)
    assert e.value.field == "ortho" and why in e.value.message and uri in e.value.message
    with rasterio.Env(**gdal_env(env)), pytest.raises(TerrainError) as e:
        Terrain.open("/vsis3/" + uri[5:])
    assert "no such file" in e.value.message


@pytest.mark.parametrize("change", ["AWS_SECRET_ACCESS_KEY", "AWS_ACCESS_KEY_ID"])
def test_wrong_credentials_are_refused_without_showing_them(s3, change):
    env, _, _ = s3
    bad = dict(env, **{change: "Wr0ngWr0ngWr0ngWr0ng"})
    roots = roots_from_env({"WITS_TERRAIN_ROOTS": f"s3://{BUCKET}"})
    resolve(f"s3://{BUCKET}/dem/a.tif", roots, "dem", env=env)  # known (and cached) as readable
    with pytest.raises(TerrainError) as e:
        resolve(f"s3://{BUCKET}/dem/a.tif", roots, "dem", env=bad)
    text = str(e.value)
    assert e.value.field == "dem" and "access denied" in text
    for secret in (*env.values(), *bad.values()):
        if secret.startswith("http") or secret == "us-east-1":
            continue
        assert secret not in text
    assert resolve(f"s3://{BUCKET}/dem/a.tif", roots, "dem", env=env).size  # the good keys still work


def test_a_process_configured_from_its_environment_reads_s3_without_its_own_env(s3):
    # What `wits` does at start (configure_gdal): afterwards plain rasterio/Terrain.open calls reach
    # the configured store. In a child process, since the setting is process-wide.
    import os
    import subprocess
    import sys

    env, folder, _ = s3
    code = ("from wits.terrain.sources import configure_gdal; from wits.terrain import Terrain; "
            "configure_gdal(); t = Terrain.open('/vsis3/%s/dem/a.tif'); print(repr(float(t.z[0, 0])))" % BUCKET)
    child_env = {k: v for k, v in os.environ.items() if not k.startswith("AWS_")}
    out = subprocess.run([sys.executable, "-c", code], env={**child_env, **env}, capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    assert float(out.stdout) == float(Terrain.open(folder / "a.tif").z[0, 0])


def test_a_server_registers_an_s3_dem_and_serves_its_tiles(s3, tmp_path):
    import time

    from server import Server

    env, folder, _ = s3
    srv = Server(tmp_path, WITS_TERRAIN_ROOTS=f"s3://{BUCKET}/dem", WITS_DEMO_PLAN="0", **env)
    try:
        with srv.client() as c:
            outside = c.post("/api/terrains/register", json={"name": "o", "dem": f"s3://{BUCKET}/ortho/o.tif"})
            assert outside.status_code == 422 and outside.json()["error"]["field"] == "dem"
            missing = c.post("/api/terrains/register", json={"name": "m", "dem": f"s3://{BUCKET}/dem/none.tif"})
            assert missing.status_code == 422 and "no such object" in missing.json()["error"]["message"]
            r = c.post("/api/terrains/register", json={"name": "remote", "dem": f"s3://{BUCKET}/dem/a.tif"})
            assert r.status_code == 202, r.text
            deadline = time.monotonic() + 60
            while (t := c.get(f"/api/terrains/{r.json()['id']}").json())["status"] == "preparing":
                assert time.monotonic() < deadline
                time.sleep(0.3)
            assert t["status"] == "ready", t
            z = t["tiles"]["height_zoom"]
            tile = c.get(t["tiles"]["heights"].format(z=z, x=0, y=0))
            assert tile.status_code == 200, tile.text
            samples = np.frombuffer(tile.content, "<f4").reshape(258, 258)
            local = Terrain.open(folder / "a.tif").z
            # At height_zoom the samples are DEM cells; the tile's top-left pixel is the DEM's first cell.
            np.testing.assert_allclose(samples[1:61, 1:81], local, equal_nan=True)
    finally:
        srv.stop()
