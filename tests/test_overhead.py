"""Overhead images (wits.terrain.overhead): DEM-synthesized view and orthoimage registration."""
from __future__ import annotations

import math
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
import rasterio
from shared import DATA, need
from affine import Affine
from rasterio.crs import CRS
from rasterio.errors import NotGeoreferencedWarning
from rasterio.warp import transform as transform_points

from wits import WitsError
from wits.errors import InputError, TerrainError
from wits.terrain.overhead import register_ortho, synthesize_overhead

# Warnings are errors here: a flat or all-NaN DEM must not divide by zero, quietly or not.
pytestmark = pytest.mark.filterwarnings("error")

GALE = DATA / "gale"
UTM33, UTM34 = "EPSG:32633", "EPSG:32634"


def _write(path, data, *, crs=None, transform=None, driver="GTiff", **profile):
    """Write a (bands, rows, cols) array; no transform means no georeferencing at all."""
    data = np.asarray(data)
    kw = dict(driver=driver, width=data.shape[2], height=data.shape[1], count=data.shape[0],
              dtype=data.dtype.name, **profile)
    if crs is not None:
        kw["crs"] = crs
    if transform is not None:
        kw["transform"] = transform
    with warnings.catch_warnings():  # rasterio warns about what we write on purpose
        warnings.simplefilter("ignore", NotGeoreferencedWarning)
        with rasterio.open(path, "w", **kw) as dst:
            dst.write(data)
    return path


def _luma(img):
    return img[..., :3].astype(float).sum(axis=-1)


# -- synthesize_overhead --------------------------------------------------------------------
def _grid(n, cell):
    c = (np.arange(n) + 0.5) * cell
    return np.meshgrid(c, n * cell - c)  # x east, y north, row 0 north


def test_synth_shape_dtype_and_nodata_transparent():
    z = np.random.default_rng(0).normal(size=(40, 60)).cumsum(axis=1)
    z[:, :5] = np.nan      # an all-NaN edge
    z[20, 30] = np.inf     # inf is nodata too
    img = synthesize_overhead(z, (0.5, 0.25))
    assert img.shape == (40, 60, 4) and img.dtype == np.uint8
    alpha = img[..., 3]
    assert (alpha[:, :5] == 0).all() and alpha[20, 30] == 0
    assert (img[:, :5] == 0).all()                 # transparent black, no stray colour
    assert (alpha[:, 5:][~np.isinf(z[:, 5:])] == 255).all()


def test_synth_all_nan_and_flat():
    assert not synthesize_overhead(np.full((7, 9), np.nan), 1.0).any()
    flat = synthesize_overhead(np.full((16, 16), -4500.0), 0.1)
    assert (flat[..., 3] == 255).all()
    assert (flat == flat[0, 0]).all()              # one colour: no ramp, no relief
    assert synthesize_overhead(np.zeros((1, 1)), 1.0)[0, 0, 3] == 255


def test_ridge_lit_from_north_west():
    # A ridge running NE-SW; the sun (azimuth 315) faces its north-west flank.
    x, y = _grid(101, 1.0)
    d_nw = (-(x - 50.5) + (y - 50.5)) / math.sqrt(2)  # distance towards the NW
    z = np.maximum(0.0, 30.0 - np.abs(d_nw)) * 0.5
    face = np.argwhere((d_nw > 3) & (d_nw < 25))      # NW face; cell (i, j) mirrors to
    mirror = (100 - face[:, 1], 100 - face[:, 0])     # (100 - j, 100 - i) on the SE face
    for azimuth, nw_brighter in ((315.0, True), (135.0, False)):
        luma = _luma(synthesize_overhead(z, 1.0, sun_azimuth_deg=azimuth))
        # Same heights on both sides, so the ramp colour matches and only the shade differs.
        nw, se = luma[face[:, 0], face[:, 1]], luma[mirror]
        assert ((nw > se + 60) if nw_brighter else (se > nw + 60)).all()


def test_higher_terrain_gets_lighter_colour_and_outliers_do_not_flatten_ramp():
    x, y = _grid(120, 1.0)
    z = np.where(np.hypot(x - 60, y - 60) < 30, 10.0, 0.0)  # flat mesa on a flat plain
    z[0, 0] = 1e5                                            # one wild outlier
    img = synthesize_overhead(z, 1.0)
    top, plain = img[60, 60].astype(int), img[110, 110].astype(int)
    assert top[:3].sum() > plain[:3].sum() + 150             # pale dust vs dark basalt
    assert plain[0] > plain[2] and top[0] > top[2]           # red over blue: Mars tones


def test_synth_rejects_bad_input():
    with pytest.raises(InputError):
        synthesize_overhead(np.zeros(5), 1.0)
    with pytest.raises(InputError):
        synthesize_overhead(np.zeros((3, 3)), 0.0)
    with pytest.raises(InputError):
        synthesize_overhead(np.zeros((3, 3)), 1.0, sun_altitude_deg=-5)


def test_synth_4096_squared_is_fast():
    z = np.random.default_rng(1).normal(size=(4096, 4096)).astype(np.float32)
    synthesize_overhead(z[:64, :64], 0.25)                   # JIT warm-up (cached on disk)
    t = time.perf_counter()
    img = synthesize_overhead(z, 0.25)
    assert img.shape == (4096, 4096, 4)
    assert time.perf_counter() - t < 10.0                    # ~0.1-0.3 s in practice


# -- register_ortho: the real Gale crater ortho ---------------------------------------------
@pytest.fixture(scope="module")
def gale():
    ortho, dem = GALE / "gale_ortho_0.5m.tif", GALE / "gale_dem_1m.tif"
    need(ortho), need(dem)
    with rasterio.open(ortho) as src:
        pixels, shape = np.moveaxis(src.read(), 0, -1), src.shape
    with rasterio.open(dem) as src:
        return ortho, tuple(src.bounds), src.crs.to_wkt(), src.shape, pixels, shape


def test_gale_at_own_resolution_reproduces_the_source(gale):
    ortho, bounds, crs, _, pixels, shape = gale
    img = register_ortho(ortho, bounds=bounds, crs_wkt=crs, shape=shape)
    assert img.shape == pixels.shape and img.dtype == np.uint8
    assert np.array_equal(img[..., 3] == 0, pixels[..., 3] == 0)
    assert 0.05 < (pixels[..., 3] == 0).mean() < 0.15
    ok = pixels[..., 3] > 0
    assert np.abs(img[ok].astype(int) - pixels[ok]).max() <= 1


def test_gale_at_dem_resolution_has_dem_shape(gale):
    ortho, bounds, crs, dem_shape, pixels, _ = gale
    img = register_ortho(ortho, bounds=bounds, crs_wkt=crs, shape=dem_shape)
    assert img.shape == dem_shape + (4,)
    assert (img[..., 3] == 0).mean() == pytest.approx((pixels[..., 3] == 0).mean(), abs=0.01)
    # Each 1 m cell averages its 2 x 2 half-metre pixels where they are all opaque.
    blocks = pixels.reshape(dem_shape[0], 2, dem_shape[1], 2, 4).astype(float)
    full = (blocks[..., 3] > 0).all(axis=(1, 3))
    mean = blocks[..., :3].mean(axis=(1, 3))
    assert np.abs(img[..., :3][full] - mean[full]).max() <= 1.0


# -- register_ortho: generated files --------------------------------------------------------
X0, Y0 = 500000.0, 4000000.0  # a 100 m x 100 m DEM in UTM 33N, 1 m cells
DEM_BOUNDS, DEM_SHAPE = (X0, Y0, X0 + 100, Y0 + 100), (100, 100)


def test_jp2_over_part_of_the_dem(tmp_path):
    rgb = np.zeros((3, 100, 50), np.uint8)
    rgb[0], rgb[1], rgb[2] = 180, 100, 60
    rgb[:, 10, 20] = 255                                    # marker at row 10, col 20
    path = _write(tmp_path / "west.jp2", rgb, driver="JP2OpenJPEG", crs=UTM33,
                  transform=Affine(1, 0, X0, 0, -1, Y0 + 100), QUALITY=100, REVERSIBLE="YES")
    img = register_ortho(path, bounds=DEM_BOUNDS, crs_wkt=CRS.from_string(UTM33).to_wkt(),
                         shape=DEM_SHAPE)
    assert (img[:, :50, 3] == 255).all() and (img[:, 50:] == 0).all()
    assert tuple(img[50, 30]) == (180, 100, 60, 255)
    assert np.unravel_index(np.argmax(_luma(img)), DEM_SHAPE) == (10, 20)


def test_png_with_world_file_and_no_crs(tmp_path):
    rgb = np.full((3, 20, 30), 40, np.uint8)
    rgb[:, 5, 7] = 255                                      # centre x = 115, y = 189
    path = _write(tmp_path / "view.png", rgb, driver="PNG")
    # World file: pixel size x, rotations, pixel size y, centre of the top-left pixel.
    (tmp_path / "view.pgw").write_text("2.0\n0.0\n0.0\n-2.0\n101.0\n199.0\n")
    for crs in (UTM33, None):
        img = register_ortho(path, bounds=(110, 170, 150, 200), crs_wkt=crs, shape=(30, 40))
        assert (img[..., 3] == 255).all()
        bright = np.argwhere(_luma(img) > 3 * 150)
        assert bright.min(axis=0).tolist() == [10, 4] and bright.max(axis=0).tolist() == [11, 5]


def test_grey_16bit_with_nodata_is_stretched_and_masked(tmp_path):
    z = np.tile(np.linspace(1000, 3000, 64), (64, 1)).astype(np.uint16)[None]
    z[0, :, :8] = 0                                         # nodata strip in the west
    path = _write(tmp_path / "grey16.tif", z, crs=UTM33, nodata=0,
                  transform=Affine(100 / 64, 0, X0, 0, -100 / 64, Y0 + 100))
    img = register_ortho(path, bounds=DEM_BOUNDS, crs_wkt=UTM33, shape=(64, 64))
    assert (img[:, :8, 3] == 0).all() and (img[:, 9:, 3] == 255).all()
    assert (img[..., 0] == img[..., 1]).all() and (img[..., 1] == img[..., 2]).all()
    assert img[32, 9, 0] < 15 and img[32, -1, 0] > 240     # 2-98 % stretch fills 0-255


def test_grey_alpha_and_float_nan_are_transparent(tmp_path):
    grey = np.stack([np.full((10, 10), 77, np.uint8), np.zeros((10, 10), np.uint8)])
    grey[1, :, :5] = 255                                    # 2 bands: grey + (untagged) alpha
    flt = np.linspace(0, 1, 100, dtype=np.float32).reshape(1, 10, 10)
    flt[0, :, 5:] = np.nan                                  # float: NaN is no data
    t = Affine(10, 0, X0, 0, -10, Y0 + 100)
    for name, data in (("ga.tif", grey), ("f.tif", flt)):
        img = register_ortho(_write(tmp_path / name, data, crs=UTM33, transform=t),
                             bounds=DEM_BOUNDS, crs_wkt=UTM33, shape=(10, 10))
        assert (img[:, :5, 3] == 255).all() and (img[:, 5:] == 0).all(), name
    assert tuple(img[0, 0]) == (0, 0, 0, 255) and img[9, 4, 0] == 255  # float stretched


def test_ortho_in_another_utm_zone_lands_in_place(tmp_path):
    # Near 18 E, the edge between zones 33 and 34: the two grids differ by ~470 km and ~4 deg.
    (px,), (py,) = transform_points("EPSG:4326", UTM33, [18.0005], [45.0])
    left, top = math.floor(px) - 100, math.floor(py) + 100
    rgb = np.full((3, 200, 200), 60, np.uint8)
    markers = {0: (100, 100), 2: (100, 170)}                # red at P, blue 70 m east of it
    for band, (r, c) in markers.items():
        rgb[:, r - 1:r + 2, c - 1:c + 2] = 0
        rgb[band, r - 1:r + 2, c - 1:c + 2] = 255
    path = _write(tmp_path / "utm33.tif", rgb, crs=UTM33, transform=Affine(1, 0, left, 0, -1, top))
    (qx,), (qy,) = transform_points(UTM33, UTM34, [px], [py])
    cx, cy = math.floor(qx), math.floor(qy)
    bounds = (cx - 100, cy - 100, cx + 100, cy + 100)
    img = register_ortho(path, bounds=bounds, crs_wkt=UTM34, shape=(200, 200)).astype(int)
    for band, (r, c) in markers.items():
        # Where the marker centre lands, computed independently through PROJ.
        (ex,), (ey,) = transform_points(UTM33, UTM34, [left + c + 0.5], [top - r - 0.5])
        want = np.array([bounds[3] - ey - 0.5, ex - bounds[0] - 0.5])
        score = 2 * img[..., band] - img[..., :3].sum(axis=-1)
        got = np.array(np.unravel_index(np.argmax(score), score.shape))
        assert np.abs(got - want).max() <= 1.0, (band, got, want)
    assert (img[..., 3] == 255).mean() > 0.9                 # rotated: the corners stay empty


def test_no_georeferencing_is_refused(tmp_path):
    path = _write(tmp_path / "plain.png", np.zeros((3, 8, 8), np.uint8), driver="PNG")
    with pytest.raises(TerrainError, match="no georeferencing") as info:
        register_ortho(path, bounds=DEM_BOUNDS, crs_wkt=UTM33, shape=DEM_SHAPE)
    assert info.value.field == "ortho" and isinstance(info.value, WitsError)


def test_unreadable_files_are_refused(tmp_path):
    text = tmp_path / "notes.tif"
    text.write_text("this is not a raster\n")
    good = _write(tmp_path / "good.tif",
                  np.random.default_rng(0).integers(0, 255, (3, 512, 512), dtype=np.uint8),
                  crs=UTM33, transform=Affine(100 / 512, 0, X0, 0, -100 / 512, Y0 + 100),
                  tiled=True, compress="deflate")
    truncated = tmp_path / "truncated.tif"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    for path in (text, truncated, tmp_path / "missing.tif"):
        with pytest.raises(TerrainError, match="cannot read orthoimage") as info:
            register_ortho(path, bounds=DEM_BOUNDS, crs_wkt=UTM33, shape=DEM_SHAPE)
        assert info.value.field == "ortho"
        assert "Traceback" not in str(info.value)


def test_no_overlap_and_incompatible_crs_are_refused(tmp_path):
    path = _write(tmp_path / "far.tif", np.ones((1, 10, 10), np.uint8), crs=UTM33,
                  transform=Affine(1, 0, X0 + 1000, 0, -1, Y0 + 100))
    with pytest.raises(TerrainError, match="does not overlap"):
        register_ortho(path, bounds=DEM_BOUNDS, crs_wkt=UTM33, shape=DEM_SHAPE)
    edge = _write(tmp_path / "edge.tif", np.ones((1, 10, 10), np.uint8), crs=UTM33,
                  transform=Affine(1, 0, X0 + 100, 0, -1, Y0 + 100))  # touches the east edge
    with pytest.raises(TerrainError, match="does not overlap"):
        register_ortho(edge, bounds=DEM_BOUNDS, crs_wkt=UTM33, shape=DEM_SHAPE)
    mars = ('PROJCS["Mars eqc",GEOGCS["Mars 2000",DATUM["D_Mars_2000",SPHEROID["Mars",3396190,0]],'
            'PRIMEM["Reference_Meridian",0],UNIT["degree",0.0174532925199433]],'
            'PROJECTION["Equirectangular"],PARAMETER["standard_parallel_1",0],'
            'PARAMETER["central_meridian",0],PARAMETER["false_easting",0],'
            'PARAMETER["false_northing",0],UNIT["metre",1]]')
    with pytest.raises(TerrainError, match="cannot transform"):
        register_ortho(path, bounds=DEM_BOUNDS, crs_wkt=mars, shape=DEM_SHAPE)


def test_register_rejects_bad_arguments(tmp_path):
    path = _write(tmp_path / "o.tif", np.ones((1, 10, 10), np.uint8), crs=UTM33,
                  transform=Affine(10, 0, X0, 0, -10, Y0 + 100))
    with pytest.raises(InputError):
        register_ortho(path, bounds=(X0, Y0, X0, Y0 + 100), crs_wkt=UTM33, shape=DEM_SHAPE)
    with pytest.raises(InputError):
        register_ortho(path, bounds=DEM_BOUNDS, crs_wkt=UTM33, shape=(0, 10))
    with pytest.raises(InputError):
        register_ortho(path, bounds=DEM_BOUNDS, crs_wkt="not a crs", shape=DEM_SHAPE)


def test_another_threads_missing_geotransform_is_not_taken_for_this_orthos(gale):
    """A server prepares one terrain's tiles (rasters without a geotransform: NotGeoreferencedWarning)
    while it opens another terrain's ortho: that warning is process-wide, and was recorded as this
    ortho's ("has no georeferencing"; a fresh-clone run's upload test got 422 from it)."""
    import threading
    import warnings

    from rasterio.errors import NotGeoreferencedWarning
    from wits.terrain.ortho import _open

    ortho, bounds, crs, dem_shape, _, _ = gale
    stop = threading.Event()

    def other_terrain():
        while not stop.is_set():
            warnings.warn("Dataset has no geotransform", NotGeoreferencedWarning)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NotGeoreferencedWarning)
        noise = threading.Thread(target=other_terrain)
        noise.start()
        try:
            for _ in range(40):
                _open(str(ortho)).close()
                assert register_ortho(ortho, bounds=bounds, crs_wkt=crs, shape=(32, 32)).shape == (32, 32, 4)
        finally:
            stop.set()
            noise.join()
