"""wits.terrain.prepare: the prepared files of docs/tiles.md, checked against the sources by rasterio reads."""
import json

import numpy as np
import pytest
import rasterio
import rasterio.shutil
from rasterio.transform import from_origin
from rasterio.warp import Resampling, calculate_default_transform, reproject
from rasterio.windows import Window

from wits import Terrain, TerrainError
from wits.terrain.overhead import synthesize_overhead
from wits.terrain.prepare import content_version, prepare_terrain, prepared_dir, read_meta
from wits.terrain.tiling import LOCAL_CRS_WKT

from utm_dem import CELL, NORTH, SIZE, WEST, write_utm_dem


def _out(tmp_path, tag="t"):
    return prepared_dir(tmp_path / "data", content_version({"test": tag}))


def _ortho(path, crs="EPSG:32611", *, cog=False, west=WEST, north=NORTH, res=CELL / 2, n=SIZE * 2):
    """An 8-bit RGB ortho with a gradient, optionally as a COG with overviews."""
    img = np.zeros((3, n, n), np.uint8)
    img[0] = np.arange(n)[None, :] % 256
    img[1] = np.arange(n)[:, None] % 256
    img[2] = 128
    plain = path.with_suffix(".plain.tif") if cog else path
    with rasterio.open(plain, "w", driver="GTiff", width=n, height=n, count=3, dtype="uint8", crs=crs,
                       transform=from_origin(west, north, res, res)) as ds:
        ds.write(img)
    if cog:
        rasterio.shutil.copy(plain, path, driver="COG", COMPRESS="JPEG", BLOCKSIZE=256, OVERVIEWS="AUTO")
    return path


def test_synthetic_files_are_cogs_equal_to_the_terrain(tmp_path):
    t = Terrain.synthetic(seed=2, size_m=60.0, cell_size=0.1)
    meta = prepare_terrain(t, _out(tmp_path))
    for key in ("version", "dem", "hillshade", "ortho", "bounds", "crs", "cell_size", "ortho_res", "minzoom",
                "maxzoom", "height_zoom"):
        assert key in meta
    assert meta["ortho"] is None and meta["crs"] is None and meta["bounds"] == list(t.bounds)
    assert (meta["minzoom"], meta["maxzoom"], meta["height_zoom"]) == (0, 2, 2)  # 600 cells: 3 tiles at zoom 2
    with rasterio.open(meta["dem"]) as ds:
        assert ds.tags(ns="IMAGE_STRUCTURE")["LAYOUT"] == "COG"
        assert ds.compression.name == "deflate" and ds.tags(ns="IMAGE_STRUCTURE").get("PREDICTOR") == "3"
        assert ds.dtypes == ("float32",) and np.isnan(ds.nodata) and ds.block_shapes[0] == (512, 512)
        assert ds.overviews(1) == [2, 4]  # down to the zoom-0 tile: factor 2^height_zoom (docs/tiles.md)
        assert ds.crs.to_wkt() == rasterio.crs.CRS.from_wkt(LOCAL_CRS_WKT).to_wkt()
        assert np.array_equal(ds.read(1, window=Window(100, 200, 300, 50)), t.z[200:250, 100:400])
        assert ds.transform.c == t.origin[0] and ds.transform.f == t.origin[1]
    with rasterio.open(meta["hillshade"]) as ds:
        assert ds.count == 4 and ds.tags(ns="IMAGE_STRUCTURE")["LAYOUT"] == "COG" and ds.overviews(1)
        assert np.array_equal(np.moveaxis(ds.read(), 0, -1), synthesize_overhead(t.z, t.resolution))
    for k, name in enumerate(meta["pyramid"], start=1):
        assert np.array_equal(np.load(name), t.pyramid().level(k), equal_nan=True)
    assert read_meta(_out(tmp_path)) == meta  # meta.json on disk says the same


def test_block_wise_hillshade_of_a_memory_mapped_dem_equals_the_whole_one(tmp_path):
    # 2600 x 1800 cells: 4 M-cell blocks of 1536 rows, so block edges (with their halo rows) are crossed.
    rng = np.random.default_rng(5)
    z = np.cumsum(rng.normal(size=(2600, 1800)).astype(np.float32), axis=0)
    z[1535:1538, 40:90] = np.nan  # nodata right at a block edge
    path = tmp_path / "dem.f32"
    z.tofile(path)
    mm = np.memmap(path, dtype=np.float32, mode="r", shape=z.shape)
    t = Terrain(z=mm, origin=(0.0, 2600.0), resolution=(1.0, 1.0))
    meta = prepare_terrain(t, _out(tmp_path))
    with rasterio.open(meta["hillshade"]) as ds:
        assert np.array_equal(np.moveaxis(ds.read(), 0, -1), synthesize_overhead(z, 1.0))


def test_ortho_in_another_crs_is_warped_into_the_dems(tmp_path):
    dem = Terrain.open(write_utm_dem(tmp_path / "dem.tif"))
    src = _ortho(tmp_path / "ortho_utm.tif")
    # The same image in UTM 12N: the conversion must warp it back into the DEM's 11N.
    with rasterio.open(src) as s:
        transform, w, h = calculate_default_transform(s.crs, "EPSG:32612", s.width, s.height, *s.bounds)
        out = np.zeros((3, h, w), np.uint8)
        reproject(s.read(), out, src_transform=s.transform, src_crs=s.crs, dst_transform=transform,
                  dst_crs="EPSG:32612", resampling=Resampling.nearest)
    other = tmp_path / "ortho_12n.tif"
    with rasterio.open(other, "w", driver="GTiff", width=w, height=h, count=3, dtype="uint8", crs="EPSG:32612",
                       transform=transform) as ds:
        ds.write(out)
    meta = prepare_terrain(dem, _out(tmp_path), ortho=str(other))
    assert meta["ortho"].endswith("ortho.tif") and meta["layers"] == ["ortho", "hillshade"]
    with rasterio.open(meta["ortho"]) as ds:
        assert ds.crs == rasterio.crs.CRS.from_epsg(32611) and ds.compression.name == "jpeg"
        assert ds.tags(ns="IMAGE_STRUCTURE")["LAYOUT"] == "COG" and (ds.overviews(1) or max(ds.shape) <= 512)
        # Near the middle, the warped ortho shows the original gradient (red = column, green = row).
        col, row = ds.index(WEST + 20.0, NORTH - 20.0)[::-1]
        px = ds.read(window=Window(col, row, 1, 1))[:, 0, 0].astype(int)
        assert abs(px[0] - 80) <= 4 and abs(px[1] - 80) <= 4 and ds.read_masks(1, window=Window(col, row, 1, 1))[0, 0]
    assert meta["ortho_res"] == pytest.approx(CELL / 2, rel=0.05)


def test_an_ortho_that_already_is_a_cog_in_the_dem_crs_is_referenced(tmp_path):
    dem = Terrain.open(write_utm_dem(tmp_path / "dem.tif"))
    cog = _ortho(tmp_path / "ortho_cog.tif", cog=True, n=1200)  # 1200² in 256² blocks: overviews
    meta = prepare_terrain(dem, _out(tmp_path), ortho=str(cog))
    assert meta["ortho"] == str(cog) and meta["ortho_referenced"]
    assert not (_out(tmp_path) / "ortho.tif").exists()
    assert meta["maxzoom"] == meta["height_zoom"] + 1  # the ortho is twice as fine as the DEM


@pytest.mark.parametrize("case", ["off the DEM", "no georeferencing", "not an image"])
def test_a_bad_ortho_is_refused_naming_it_and_leaves_no_folder(tmp_path, case):
    dem = Terrain.open(write_utm_dem(tmp_path / "dem.tif"))
    bad = tmp_path / "bad.tif"
    if case == "off the DEM":
        _ortho(bad, west=WEST + 10_000)
    elif case == "no georeferencing":
        with rasterio.open(bad, "w", driver="GTiff", width=8, height=8, count=1, dtype="uint8") as ds:
            ds.write(np.zeros((1, 8, 8), np.uint8))
    else:
        bad.write_bytes(b"not a tiff at all")
    out = _out(tmp_path)
    with pytest.raises(TerrainError) as err:
        prepare_terrain(dem, out, ortho=str(bad))
    assert err.value.field == "ortho"
    assert not out.exists() and list(out.parent.iterdir()) == []  # no partial folder, no .part left


def test_prepared_dir_refuses_what_is_not_a_version(tmp_path):
    with pytest.raises(Exception) as err:
        prepared_dir(tmp_path, "../../etc")
    assert err.value.field == "version"


def test_meta_json_is_written_last_and_names_the_version(tmp_path):
    out = _out(tmp_path)
    prepare_terrain(Terrain.synthetic(seed=1, size_m=10.0, cell_size=0.1), out)
    assert json.loads((out / "meta.json").read_text())["version"] == out.name
    assert not list(out.rglob("*.part"))
