"""Reading real DEM files (docs/design.md §3, §9): GeoTIFF, PDS3, PDS4, ISIS3, and files that must be refused."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

rasterio = pytest.importorskip("rasterio")
from affine import Affine  # noqa: E402

import wits  # noqa: E402
from wits.rover.flags import OFF_TERRAIN  # noqa: E402

from shared import DATA, need  # noqa: E402
GALE = DATA / "gale" / "gale_dem_1m.tif"
FORMATS = DATA / "formats"


def from_origin(west, north, dx, dy) -> Affine:  # rasterio's own one warns about Affine's `*`
    return Affine(dx, 0.0, west, 0.0, -dy, north)


MARS_EQC = 'PROJCS["Mars EQC",GEOGCS["Mars",DATUM["Mars",SPHEROID["Mars",3396190,0]],PRIMEM["0",0],' \
           'UNIT["degree",0.0174532925199433]],PROJECTION["Equirectangular"],PARAMETER["standard_parallel_1",0],' \
           'PARAMETER["central_meridian",0],PARAMETER["false_easting",0],PARAMETER["false_northing",0],UNIT["metre",1]]'
POSE_COLUMNS = ("z", "pitch_deg", "roll_deg", "tilt_deg", "rocker_left_deg", "rocker_right_deg",
                "bogie_left_deg", "bogie_right_deg", "clearance_m", "wheel_step_m", "wheel_z")


@pytest.fixture(autouse=True)
def _no_home_cache(tmp_path, monkeypatch):
    """Whatever a test forgets, nothing is cached under ~/.cache."""
    monkeypatch.setenv("WITS_CACHE_DIR", str(tmp_path / "wits-cache"))


def shared(path: Path) -> Path:
    return need(path)


def masked(path: Path) -> np.ma.MaskedArray:
    with rasterio.open(path) as ds:
        return ds.read(1, masked=True)


def write(path: Path, data, crs=MARS_EQC, transform=from_origin(1000.0, 2000.0, 1.0, 1.0), **extra) -> Path:
    data = np.asarray(data)
    data = data[None] if data.ndim == 2 else data
    profile = dict(driver="GTiff", width=data.shape[2], height=data.shape[1], count=data.shape[0],
                   dtype=data.dtype, crs=crs, transform=transform)
    setup = {k: extra.pop(k) for k in ("descriptions", "units", "scales", "offsets") if k in extra}
    with rasterio.open(path, "w", **profile, **extra) as dst:
        dst.write(data)
        for k, v in setup.items():
            setattr(dst, k, v)
    return path


def refused(path, field="path", match=None, **kw) -> wits.TerrainError:
    with pytest.raises(wits.TerrainError, match=match) as info:
        wits.Terrain.open(path, **kw)
    assert info.value.field == field and len(info.value.message) > 10
    assert "Traceback" not in info.value.message
    return info.value


# -- 1-3. the shared real files --------------------------------------------
def test_gale_geotiff_opens_with_its_georeferencing():
    t = wits.Terrain.open(shared(GALE))
    with rasterio.open(GALE) as ds:
        bounds, wkt = tuple(ds.bounds), ds.crs.to_wkt()
    ref = masked(GALE)
    assert t.shape == (337, 348) and t.resolution == (1.0, 1.0) and t.cell_size == 1.0
    assert t.bounds == pytest.approx(bounds, abs=1e-6)
    assert t.crs == wkt and "Mars" in t.crs and "IAU" in t.crs
    assert t.body == "Mars" and t.metadata["source"] == "gale_dem_1m.tif" and t.metadata["driver"] == "GTiff"
    assert t.z_range == (pytest.approx(float(ref.min())), pytest.approx(float(ref.max())))
    assert t.valid_fraction == pytest.approx(ref.count() / ref.size)
    assert np.array_equal(t.z, ref.filled(np.nan).astype(np.float32), equal_nan=True)
    info = t.info()
    assert info["shape"] == [337, 348] and info["body"] == "Mars" and info["reprojected"] is False


@pytest.mark.parametrize("name", ["gale_dem_pds3.IMG", "gale_dem_isis3.cub", "gale_pds4.xml", "gale_pds4.img"])
def test_planetary_copies_of_gale_give_the_same_heights(name):
    ref = wits.Terrain.open(shared(GALE))
    t = wits.Terrain.open(shared(FORMATS / name))
    assert t.metadata["source"] == name and t.body == "Mars"
    assert t.shape == ref.shape and t.resolution == ref.resolution
    assert t.bounds == pytest.approx(ref.bounds, abs=1e-6)
    assert np.array_equal(np.isnan(t.z), np.isnan(ref.z))
    assert np.array_equal(t.z, ref.z, equal_nan=True)  # float32 copies: bit for bit


def test_all_null_isis_cube_is_refused():
    err = refused(shared(FORMATS / "polar_crater_all_null_isis3.cub"), match="no valid cell")
    assert "polar_crater_all_null_isis3.cub" in err.message


def test_isis_null_pixels_become_nan_exactly_where_gdal_masks_them():
    path = shared(FORMATS / "ares4_marth_crater_lowres_isis3.cub")
    t, ref = wits.Terrain.open(path), masked(path)
    assert t.shape == (23, 8) and t.cell_size == 1000.0 and t.body == "Mars"
    assert 0 < t.valid_fraction < 1 and t.valid_fraction == pytest.approx(ref.count() / ref.size)
    assert np.array_equal(np.isnan(t.z), np.ma.getmaskarray(ref))
    assert np.array_equal(t.z[~ref.mask], ref.compressed().astype(np.float32))


# -- 4. generated files ------------------------------------------------------
GEOGRAPHIC = pytest.mark.parametrize("crs, radius, lon0, lat0", [
    ("EPSG:4326", 6_371_008.8, 10.0, 45.0),
    ({"proj": "longlat", "R": 3396190, "no_defs": True}, 3_396_190.0, 137.37, -4.67),
], ids=["earth_lat45", "mars_gale"])
N, D = 100, 0.0001                                   # a 0.01 deg square of 0.0001 deg cells


def geographic(tmp_path, name, z, crs, lon0, lat0) -> wits.Terrain:
    west, north = lon0 - N * D / 2, lat0 + N * D / 2
    path = write(tmp_path / f"{name}.tif", z, crs=crs, transform=from_origin(west, north, D, D))
    return wits.Terrain.open(path, cache_dir=tmp_path)


@GEOGRAPHIC
def test_geographic_dem_is_reprojected_to_metres(tmp_path, crs, radius, lon0, lat0):
    lon = lon0 + (np.arange(N) + 0.5 - N / 2) * D
    lat = lat0 - (np.arange(N) + 0.5 - N / 2) * D
    plane = (100.0 + 2000.0 * (lon[None, :] - lon0) - 3000.0 * (lat[:, None] - lat0)).astype(np.float32)
    t = geographic(tmp_path, "plane", plane, crs, lon0, lat0)
    x0, y0, x1, y1 = t.bounds
    assert "reprojected_from" in t.metadata and t.info()["reprojected"] is True
    assert max(abs(v) for v in t.bounds) > 100, f"bounds look like degrees: {t.bounds}"
    assert 1 < t.cell_size < 20                     # metres, not 0.0001 "metres"
    # Extent in metres = great-circle extent of the degree box (to 1 %, or the
    # cell and a half the reprojected grid may gain by rounding up to whole cells).
    assert x1 - x0 == pytest.approx(radius * math.radians(N * D) * math.cos(math.radians(lat0)), rel=0.01,
                                    abs=1.5 * t.resolution[0])
    assert y1 - y0 == pytest.approx(radius * math.radians(N * D), rel=0.01, abs=1.5 * t.resolution[1])
    valid = t.z[~np.isnan(t.z)]
    assert t.valid_fraction > 0.9
    assert valid.min() >= plane.min() - 1e-3 and valid.max() <= plane.max() + 1e-3
    # The grid's centre may sit up to one cell (~8 m, i.e. ~0.2 m of this plane) off the source's.
    assert float(t.height((x0 + x1) / 2, (y0 + y1) / 2)) == pytest.approx(100.0, abs=0.25)
    marker = np.zeros((N, N), np.float32)
    marker[20:23, 70:73] = 50.0                     # centred 71.5 % east, 21.5 % down from the north
    m = geographic(tmp_path, "marker", marker, crs, lon0, lat0)
    r, c = np.unravel_index(np.nanargmax(m.z), m.shape)
    assert (c + 0.5) / m.shape[1] == pytest.approx(0.715, abs=0.03)
    assert (r + 0.5) / m.shape[0] == pytest.approx(0.215, abs=0.03)
    assert float(np.nanmax(m.z)) == pytest.approx(50.0, abs=1.0)


@GEOGRAPHIC
def test_reprojected_cells_keep_the_metric_size_of_the_degree_cells(tmp_path, crs, radius, lon0, lat0):
    t = geographic(tmp_path, "flat", np.full((N, N), 5.0, np.float32), crs, lon0, lat0)
    cell_x = radius * math.radians(D) * math.cos(math.radians(lat0))   # 7.86 m at 45 deg on Earth
    cell_y = radius * math.radians(D)                                  # 11.1 m
    assert t.resolution == pytest.approx((cell_x, cell_y), rel=0.05), (t.resolution, cell_x, cell_y)


PDS3_LABEL = """PDS_VERSION_ID = PDS3
RECORD_TYPE = FIXED_LENGTH
RECORD_BYTES = {record}
FILE_RECORDS = {rows}
^IMAGE = ("{image}", 1)
OBJECT = IMAGE
  LINES = {rows}
  LINE_SAMPLES = {cols}
  BANDS = 1
  SAMPLE_TYPE = PC_REAL
  SAMPLE_BITS = 32
  UNIT = METER
  MISSING_CONSTANT = -9999.0
END_OBJECT = IMAGE
OBJECT = IMAGE_MAP_PROJECTION
  ^DATA_SET_MAP_PROJECTION = "DSMAP.CAT"
  MAP_PROJECTION_TYPE = "EQUIRECTANGULAR"
  A_AXIS_RADIUS = 3396.19 <KM>
  B_AXIS_RADIUS = 3396.19 <KM>
  C_AXIS_RADIUS = 3396.19 <KM>
  FIRST_STANDARD_PARALLEL = 0.0 <DEG>
  CENTER_LATITUDE = 0.0 <DEG>
  CENTER_LONGITUDE = 0.0 <DEG>
  POSITIVE_LONGITUDE_DIRECTION = EAST
  MAP_SCALE = 0.002 <KM/PIXEL>
  LINE_PROJECTION_OFFSET = 1000.0 <PIXEL>
  SAMPLE_PROJECTION_OFFSET = -2000.0 <PIXEL>
END_OBJECT = IMAGE_MAP_PROJECTION
END
"""


@pytest.mark.parametrize("opened", ["dem.LBL", "dem.IMG"])
def test_detached_label_pds3(tmp_path, opened):
    rows, cols = 30, 40
    z = np.linspace(-2500.0, -2400.0, rows * cols, dtype="<f4").reshape(rows, cols)
    z[3, 4] = z[10, 20] = -9999.0
    (tmp_path / "dem.IMG").write_bytes(z.tobytes())
    (tmp_path / "dem.LBL").write_text(PDS3_LABEL.format(record=4 * cols, rows=rows, cols=cols, image="dem.IMG"))
    with rasterio.open(tmp_path / "dem.LBL") as ds:
        bounds = tuple(ds.bounds)
    t = wits.Terrain.open(tmp_path / opened, cache_dir=tmp_path)
    assert t.metadata["driver"] == "PDS" and t.body == "Mars"
    assert t.shape == (rows, cols) and t.resolution == pytest.approx((2.0, 2.0))
    assert t.bounds == pytest.approx(bounds) and t.bounds[0] == pytest.approx(4000.0, abs=2.0)
    assert np.isnan(t.z[3, 4]) and np.isnan(t.z[10, 20]) and np.isnan(t.z).sum() == 2
    keep = z != -9999.0
    assert np.array_equal(t.z[keep], z[keep])


def _truncated(p: Path) -> Path:
    write(p, np.random.default_rng(0).normal(size=(256, 256)).astype(np.float32))
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])
    return p


BAD_FILES = {  # name: (make it, what the message says)
    "random.tif": (lambda p: p.write_bytes(np.random.default_rng(1).bytes(4096)), "not a raster"),
    "truncated.tif": (_truncated, "truncated or corrupt"),
    "notes.txt": (lambda p: p.write_text("This is not a DEM.\nJust notes about a drive.\n"), "not a raster"),
    "empty.tif": (lambda p: p.write_bytes(b""), "not a raster"),
    "folder.tif": (lambda p: p.mkdir(), "is a folder"),
    "missing.tif": (lambda p: None, "no such file"),
}


@pytest.mark.parametrize("name", BAD_FILES)
def test_bad_files_raise_a_terrain_error_naming_the_path(tmp_path, name):
    make, says = BAD_FILES[name]
    make(tmp_path / name)
    err = refused(tmp_path / name, match=says)
    assert name in err.message


def test_band_choice(tmp_path):
    z = np.stack([np.full((8, 8), 10.0 * (k + 1), np.float32) for k in range(3)])
    refused(write(tmp_path / "three.tif", z), field="band", match="band=N")
    assert float(np.nanmax(wits.Terrain.open(tmp_path / "three.tif", band=2).z)) == 20.0
    refused(tmp_path / "three.tif", field="band", band=4)
    named = write(tmp_path / "named.tif", z, descriptions=("slope", "height", "roughness"))
    t = wits.Terrain.open(named)
    assert t.metadata["band"] == 2 and float(t.z[0, 0]) == 20.0
    rgb = np.random.default_rng(2).integers(0, 255, (3, 8, 8), dtype=np.uint8)
    refused(write(tmp_path / "rgb.tif", rgb, photometric="RGB"), field="band", match="image")


def test_non_metric_units_are_refused(tmp_path):
    z = np.ones((8, 8), np.float32)
    refused(write(tmp_path / "feet.tif", z, units=("ft",)), match=r"'ft', not metres")
    refused(write(tmp_path / "ny.tif", z, crs="EPSG:2263", transform=from_origin(980000, 200000, 3, 3)),
            match=r"foot.*not metres")


def test_georeferencing_needed_but_crs_optional(tmp_path):
    z = np.arange(64, dtype=np.float32).reshape(8, 8)
    with pytest.warns(rasterio.errors.NotGeoreferencedWarning):
        refused(write(tmp_path / "bare.tif", z, crs=None, transform=None), match="no georeferencing")
    t = wits.Terrain.open(write(tmp_path / "local.tif", z, crs=None, transform=from_origin(10, 20, 0.5, 0.5)))
    assert t.crs is None and t.body is None and t.bounds == (10.0, 16.0, 14.0, 20.0)
    assert np.array_equal(t.z, z)


def test_integer_dem_is_scaled_and_nodata_is_nan(tmp_path):
    raw = np.arange(-50, 50, dtype=np.int16).reshape(10, 10) * 7
    raw[4, 5] = -32768
    t = wits.Terrain.open(write(tmp_path / "int.tif", raw, nodata=-32768, scales=(0.5,), offsets=(-100.0,)))
    expect = raw.astype(np.float32) * 0.5 - 100.0
    expect[4, 5] = np.nan
    assert t.z.dtype == np.float32 and np.isnan(t.z[4, 5]) and t.valid_fraction == 0.99
    assert np.array_equal(t.z, expect, equal_nan=True)
    assert t.z_range == (float(np.nanmin(expect)), float(np.nanmax(expect)))


# -- 5-6. memory map and simulations on the real DEM ----------------------------
def _route(t, out=False):
    x0, y0, x1, y1 = t.bounds
    pts = [(x0 + 30, y0 + 30), (x0 + 170, y0 + 200), (x1 - 40, y1 - 30), (x1 - 60, y0 + 40)]
    return pts + [(x1 + 30, y0 + 120)] if out else pts


def _same_samples(a, b):
    assert a.keys() == b.keys()
    for k in a:
        va, vb = np.asarray(a[k]), np.asarray(b[k])
        nan_ok = va.dtype.kind in "fc"
        assert np.array_equal(va, vb, equal_nan=nan_ok), k


def test_memory_map_matches_in_memory_and_reuses_its_cache(tmp_path):
    ram = wits.Terrain.open(shared(GALE))
    mm = wits.Terrain.open(GALE, memory_map=True, cache_dir=tmp_path)
    assert ram.in_memory and not mm.in_memory and isinstance(mm.z, np.memmap)
    assert Path(mm.z.filename).is_relative_to(tmp_path)
    assert np.array_equal(np.asarray(mm.z), ram.z, equal_nan=True)
    assert mm.z_range == ram.z_range and mm.valid_fraction == ram.valid_fraction
    files = sorted(tmp_path.rglob("*"))
    again = wits.Terrain.open(GALE, memory_map=True, cache_dir=tmp_path)
    assert Path(again.z.filename) == Path(mm.z.filename) and sorted(tmp_path.rglob("*")) == files
    a = wits.simulate(ram, "m2020", _route(ram), step=0.05)
    b = wits.simulate(mm, "m2020", _route(mm), step=0.05)
    _same_samples(a.samples, b.samples)
    assert a.summary == b.summary and a.violations == b.violations


def test_m2020_drive_across_gale_has_poses_except_off_the_dem():
    t = wits.Terrain.open(shared(GALE))
    r = wits.simulate(t, "m2020", _route(t, out=True), step=0.05)
    s = r.samples
    off = (s.flags & OFF_TERRAIN) != 0
    numbers_off = []
    for name in POSE_COLUMNS:
        col = np.asarray(s[name], dtype=float).reshape(len(s), -1)
        assert not np.isnan(col[~off]).any(), f"NaN in {name} on the DEM"
        numbers_off += [name] if not np.isnan(col[off]).all() else []
    x0, y0, x1, y1 = t.bounds
    outside = (s.x < x0) | (s.x > x1) | (s.y < y0) | (s.y > y1)
    assert outside.sum() > 100 and off[outside].all()
    assert off.sum() < outside.sum() + 200           # only near and beyond the edge
    assert r.summary["flag_counts"]["off_terrain"] == int(off.sum())
    assert any(v["flag"] == "off_terrain" for v in r.violations)
    assert np.nanmin(s.z) > t.z_range[0] - 5 and np.nanmax(s.z) < t.z_range[1] + 5
    # Poses docstring: "Poses flagged off_terrain or unreachable carry NaN, never numbers."
    assert numbers_off == [], f"off-terrain poses carry numbers in {numbers_off}"
