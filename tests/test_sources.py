"""Terrain data roots and source paths (wits.terrain.sources): real folders, files and symlinks."""
from __future__ import annotations

import os
from pathlib import Path

import pytest
import rasterio

from wits import InputError, TerrainError, WitsError
from wits.terrain.sources import Root, gdal_env, resolve, roots_from_env


@pytest.fixture
def tree(tmp_path):
    """data/import/{dem.tif, sub/o.tif, out.tif -> ../secret.tif, sub-link -> /outside}, data/secret.tif."""
    data = tmp_path / "data"
    (data / "import" / "sub").mkdir(parents=True)
    (data / "import" / "dem.tif").write_bytes(b"dem")
    (data / "import" / "sub" / "o.tif").write_bytes(b"ortho")
    (data / "secret.tif").write_bytes(b"secret")
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "x.tif").write_bytes(b"x")
    os.symlink(data / "secret.tif", data / "import" / "out.tif")
    os.symlink(tmp_path / "outside", data / "import" / "sub-link")
    return data


def test_default_root_is_the_import_folder_of_the_data_dir(tree):
    assert roots_from_env({}, data_dir=tree) == [Root("file", path=(tree / "import").resolve())]
    assert roots_from_env({"WITS_TERRAIN_ROOTS": "  "}, data_dir=tree)[0].path == (tree / "import").resolve()


def test_roots_split_on_colons_but_keep_s3_urls_whole(tmp_path):
    roots = roots_from_env({"WITS_TERRAIN_ROOTS": f"s3://mars:{tmp_path}::s3://moon/lro/nac/:/srv/s3"})
    assert [str(r) for r in roots] == ["s3://mars/", str(tmp_path.resolve()), "s3://moon/lro/nac/", "/srv/s3"]
    assert roots[0].prefix == "" and roots[2].prefix == "lro/nac/"


@pytest.mark.parametrize("value", ["relative/dir", "http://example.invalid/x", "s3://No_Such", "s3://ab",
                                   ":", "/a\0b", "s3://bucket/../x"])
def test_bad_roots_are_refused_naming_the_variable(value):
    with pytest.raises(InputError) as e:
        roots_from_env({"WITS_TERRAIN_ROOTS": value})
    assert e.value.field == "WITS_TERRAIN_ROOTS"


def test_a_file_inside_a_root_resolves_to_its_real_path(tree):
    roots = roots_from_env({}, data_dir=tree)
    src = resolve(str(tree / "import" / "sub" / "o.tif"), roots, "ortho")
    assert (src.kind, src.name, src.size) == ("file", "o.tif", 5)
    assert src.gdal_path == str((tree / "import" / "sub" / "o.tif").resolve())
    assert src.uri == str(tree / "import" / "sub" / "o.tif")
    before = src.fingerprint
    (tree / "import" / "sub" / "o.tif").write_bytes(b"another ortho")
    assert resolve(src.uri, roots, "ortho").fingerprint != before  # a replaced file is another input


@pytest.mark.parametrize("text, error, words", [
    ("", InputError, "must name a file"),
    ("   ", InputError, "must name a file"),
    ("import/dem.tif", InputError, "relative"),
    ("{data}/import/../secret.tif", InputError, "'..'"),
    ("{data}/import/sub/../dem.tif", InputError, "'..'"),
    ("{data}/secret.tif", InputError, "outside the terrain roots"),
    ("{data}/import/out.tif", InputError, "outside the terrain roots"),       # symlink leading out
    ("{data}/import/sub-link/x.tif", InputError, "outside the terrain roots"),  # linked folder
    ("/etc/passwd", InputError, "outside the terrain roots"),
    ("/vsicurl/http://example.invalid/dem.tif", InputError, "only server paths and s3://"),
    ("/vsizip/{data}/import/dem.zip/dem.tif", InputError, "only server paths and s3://"),
    ("file:///etc/passwd", InputError, "only server paths and s3://"),
    ("{data}/import/missing.tif", TerrainError, "no such file"),
    ("{data}/import/sub", TerrainError, "is a folder"),
    ("{data}/import/dem.tif\0.png", InputError, "NUL"),
])
def test_bad_inputs_are_refused_naming_the_field(tree, text, error, words):
    roots = roots_from_env({}, data_dir=tree)
    with pytest.raises(error) as e:
        resolve(text.format(data=tree), roots, "dem")
    assert e.value.field == "dem" and words in e.value.message
    assert str(tree.parent / "outside") not in e.value.message  # where a link leads is not told


def test_non_text_input_is_an_input_error(tree):
    with pytest.raises(InputError) as e:
        resolve(None, roots_from_env({}, data_dir=tree), "ortho")
    assert e.value.field == "ortho" and isinstance(e.value, WitsError)


def test_an_s3_uri_needs_an_s3_root_before_anything_is_asked(tree):
    # No S3 server exists here: the refusal must come from the roots alone.
    with pytest.raises(InputError) as e:
        resolve("s3://mars-dems/dem.tif", roots_from_env({}, data_dir=tree), "dem", env={})
    assert "outside the terrain roots" in e.value.message
    s3_roots = roots_from_env({"WITS_TERRAIN_ROOTS": "s3://mars-dems/hirise"})
    for text in ("s3://mars-dems/hirise/", "s3://mars-dems", "s3://mars-dems/hirise/../x.tif",
                 "s3://user:pw@mars-dems/hirise/x.tif", "s3://mars-dems/hirise/x.tif?versionId=1"):
        with pytest.raises(InputError) as e:
            resolve(text, s3_roots, "dem", env={})
        assert e.value.field == "dem"


def test_gdal_env_maps_the_aws_variables():
    opts = gdal_env({"AWS_ACCESS_KEY_ID": "AKIAEXAMPLE", "AWS_SECRET_ACCESS_KEY": "s3cr3t",
                     "AWS_SESSION_TOKEN": "tok", "AWS_DEFAULT_REGION": "eu-west-1",
                     "AWS_ENDPOINT_URL": "https://minio.internal:9000"})
    assert opts["AWS_REGION"] == "eu-west-1"
    assert (opts["AWS_S3_ENDPOINT"], opts["AWS_HTTPS"], opts["AWS_VIRTUAL_HOSTING"]) == \
        ("minio.internal:9000", "YES", "FALSE")
    assert opts["GDAL_DISABLE_READDIR_ON_OPEN"] == "EMPTY_DIR" and int(opts["CPL_VSIL_CURL_CACHE_SIZE"]) > 16 << 20
    assert opts["session"].get_credential_options() == {
        "AWS_ACCESS_KEY_ID": "AKIAEXAMPLE", "AWS_SECRET_ACCESS_KEY": "s3cr3t", "AWS_SESSION_TOKEN": "tok"}
    assert "s3cr3t" not in repr(opts)
    with rasterio.Env(**opts):  # rasterio accepts it: credentials through the session
        from rasterio.env import getenv

        assert getenv()["AWS_SECRET_ACCESS_KEY"] == "s3cr3t" and getenv()["AWS_HTTPS"] == "YES"
    s3_only = gdal_env({"AWS_ENDPOINT_URL": "https://other:1", "AWS_ENDPOINT_URL_S3": "http://127.0.0.1:9000"})
    assert (s3_only["AWS_S3_ENDPOINT"], s3_only["AWS_HTTPS"]) == ("127.0.0.1:9000", "NO")
    assert "session" not in gdal_env({}) and "AWS_S3_ENDPOINT" not in gdal_env({})


@pytest.mark.parametrize("url", ["ftp://host:21", "minio:9000", "http://", "http://host:9000/some/path"])
def test_a_bad_endpoint_url_is_refused(url):
    with pytest.raises(InputError) as e:
        gdal_env({"AWS_ENDPOINT_URL": url})
    assert e.value.field == "AWS_ENDPOINT_URL"


def test_the_default_roots_follow_wits_data_dir(tmp_path):
    assert roots_from_env({"WITS_DATA_DIR": str(tmp_path)})[0].path == Path(tmp_path, "import").resolve()
