"""The terrain's own TileMatrixSet and its tiles, against the rule of docs/tiles.md and rasterio reads."""
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
import rasterio
import rasterio.shutil
from rasterio.enums import ColorInterp
from rasterio.io import MemoryFile
from rasterio.transform import from_origin
from rasterio.windows import Window

import shared
from wits.errors import InputError, NotFoundError, TerrainError
from wits.terrain.tiles import ReaderPool, check_tile, height_tile, image_tile
from wits.terrain.tiling import LOCAL_CRS_WKT, tile_matrix_set, zoom_levels

GALE = str(shared.GALE / "gale_dem_1m.tif")
MOON = "+proj=eqc +lat_ts=0 +lon_0=0 +R=1737400 +units=m +no_defs"
WEST, NORTH = 1000.0, 5000.0
H, W = 768, 1024  # 3 × 4 tiles of 256 at 1 m: overviews of exactly 2× and 4×


def cog(path, data, cell, crs=LOCAL_CRS_WKT, nodata=None, mask=None, **options):
    """A COG through GDAL's own driver, as wits.terrain.prepare writes them (AVERAGE overviews)."""
    count, rows, cols = data.shape
    stage = str(path) + ".stage.tif"
    with rasterio.Env(GDAL_TIFF_INTERNAL_MASK=True):
        with rasterio.open(stage, "w", driver="GTiff", width=cols, height=rows, count=count, dtype=data.dtype,
                           crs=crs, transform=from_origin(WEST, NORTH, cell, cell), nodata=nodata,
                           tiled=True) as dst:
            dst.write(data)
            if count == 4:
                dst.colorinterp = [ColorInterp.red, ColorInterp.green, ColorInterp.blue, ColorInterp.alpha]
            if mask is not None:
                dst.write_mask(mask)
        rasterio.shutil.copy(stage, path, driver="COG", BLOCKSIZE=512, OVERVIEW_RESAMPLING="AVERAGE",
                             OVERVIEW_COUNT=4, **options)
    return str(path)


def dem_array():
    z = (np.arange(H * W, dtype=np.float64).reshape(H, W) % 997 / 7.0).astype("float32")
    z[100:120, 200:230] = np.nan  # a nodata patch
    return z


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("tiles")
    rng = np.random.default_rng(7)
    rgb = rng.integers(1, 255, (3, 2 * H, 2 * W), dtype="uint8")
    mask = np.full((2 * H, 2 * W), 255, "uint8")
    mask[:50, :60] = 0
    small = np.concatenate([rgb[:, :300, :400], mask[None, :300, :400]])  # a hillshade covering one corner
    return {"dem": cog(d / "dem.tif", dem_array()[None], 1.0, nodata=np.nan, COMPRESS="DEFLATE",
                       PREDICTOR="FLOATING_POINT"),
            "ortho": cog(d / "ortho.tif", rgb, 0.5, mask=mask, COMPRESS="DEFLATE"),
            "hill": cog(d / "hill.tif", small, 1.0, COMPRESS="DEFLATE")}


@pytest.fixture(scope="module")
def tms():
    return tile_matrix_set((WEST, NORTH - H, WEST + W, NORTH), None, 1.0, 0.5)


@pytest.fixture(scope="module")
def pool():
    p = ReaderPool()
    yield p
    p.close()


def read_level(path, level, col, row, size, fill=np.nan, masked=False):
    """A rasterio window read of overview ``level`` (0 = full resolution), ``fill`` (and masked) outside.

    The window is clipped to the raster and padded here: rasterio's boundless reads go through a VRT.
    """
    extra = {} if level == 0 else {"OVERVIEW_LEVEL": level - 1}
    with rasterio.open(path, **extra) as src:
        c0, r0 = max(col, 0), max(row, 0)
        c1, r1 = min(col + size, src.width), min(row + size, src.height)
        part = src.read(window=Window(c0, r0, c1 - c0, r1 - r0), masked=True)
        out = np.ma.masked_all((src.count, size, size), dtype=part.dtype)
        out.data[:] = fill
    out[:, r0 - row:r1 - row, c0 - col:c1 - col] = part
    return out if masked else out.filled(fill)


def test_zoom_levels_follow_the_rule():
    assert zoom_levels((0, 0, 348, 337), 1.0, 0.5) == (0, 2, 1)  # Gale: 1 m DEM, 0.5 m ortho
    assert zoom_levels((0, 0, 256, 256), 1.0) == (0, 0, 0)  # exactly one tile: no second zoom
    assert zoom_levels((0, 0, 256.5, 10), 1.0) == (0, 1, 1)
    assert zoom_levels((0, 0, 20000, 6000), 1.0, 0.25) == (0, 9, 7)  # HiRISE: 2^7·256 m ≥ 20 km, 4× finer
    assert zoom_levels((0, 0, 100, 100), 1.0, 0.3)[1:] == (2, 0)  # 0.25 ≤ 0.3 < 0.5
    assert zoom_levels((0, 0, 100, 100), 1.0, 2.0)[1:] == (0, 0)  # a coarser ortho adds no zoom
    for bad, field in (({"bounds": (0, 0, 0, 10)}, "bounds"), ({"cell_size": 0}, "cell_size"),
                       ({"ortho_res": float("nan")}, "ortho_res")):
        args = {"bounds": (0, 0, 10, 10), "cell_size": 1.0, **bad}
        with pytest.raises(InputError) as err:
            zoom_levels(**args)
        assert err.value.field == field


@pytest.mark.parametrize("crs", ["gale", "moon", None])
def test_the_tile_matrix_set_is_the_rule(crs):
    if crs == "gale":
        with rasterio.open(GALE) as src:
            bounds, wkt, cell = tuple(src.bounds), src.crs.to_wkt(), src.res[0]
    else:
        bounds, wkt, cell = (-3000.0, 1200.0, 17000.0, 7200.0), MOON if crs else None, 1.0
        if crs:
            wkt = rasterio.crs.CRS.from_proj4(MOON).to_wkt()
    west, south, east, north = bounds
    minzoom, maxzoom, hz = zoom_levels(bounds, cell, cell / 4)
    tms = tile_matrix_set(bounds, wkt, cell, cell / 4)
    assert (tms.minzoom, tms.maxzoom) == (minzoom, maxzoom) == (0, hz + 2)
    for z in range(minzoom, maxzoom + 1):
        res = cell * 2.0 ** (hz - z)
        m = tms.matrix(z)
        assert m.cellSize == res and (m.tileWidth, m.tileHeight) == (256, 256)
        assert (m.matrixWidth, m.matrixHeight) == (math.ceil((east - west) / (256 * res)),
                                                   math.ceil((north - south) / (256 * res)))
        for x, y in ((0, 0), (m.matrixWidth - 1, m.matrixHeight - 1)):
            b = tms.xy_bounds(x, y, z)
            assert b.left == pytest.approx(west + x * 256 * res) and b.top == pytest.approx(north - y * 256 * res)
            assert b.right - b.left == pytest.approx(256 * res) and b.top - b.bottom == pytest.approx(256 * res)
            assert tms.is_valid(x, y, z)
        assert not tms.is_valid(m.matrixWidth, 0, z) and not tms.is_valid(0, m.matrixHeight, z)
    assert tms.matrix(0).matrixWidth == tms.matrix(0).matrixHeight == 1  # zoom 0: one tile covers the DEM
    assert tms.matrix(1).matrixWidth > 1 or tms.matrix(1).matrixHeight > 1 or hz == 0
    assert tms.matrix(hz).cellSize == cell
    if crs is None:
        assert tms.rasterio_crs == rasterio.crs.CRS.from_wkt(LOCAL_CRS_WKT)
    else:  # lon/lat on the terrain's own body, never WGS84
        body = "Mars" if crs == "gale" else "1737400"
        assert body in tms.geographic_crs.to_wkt() and tms.rasterio_crs == rasterio.crs.CRS.from_wkt(wkt)
        lon, lat = tms.lnglat(west + 1, north - 1)
        if crs == "gale":
            assert 137.3 < lon < 137.4 and -4.7 < lat < -4.6  # Gale crater


def test_a_geographic_or_broken_crs_is_refused():
    for wkt in ("EPSG:4326", "not a crs"):
        with pytest.raises(TerrainError) as err:
            tile_matrix_set((0, 0, 10, 10), rasterio.crs.CRS.from_epsg(4326).to_wkt() if wkt[0] == "E" else wkt, 1.0)
        assert err.value.field == "crs"


def test_tiles_outside_the_matrix_are_refused_naming_the_index(tms):
    check_tile(tms, 3, 7, 5)  # the last tile of the finest zoom
    for (z, x, y), field in (((4, 0, 0), "z"), ((-1, 0, 0), "z"), ((3, 8, 0), "x"), ((3, 0, 6), "y"),
                             ((0, -1, 0), "x")):
        with pytest.raises(NotFoundError) as err:
            check_tile(tms, z, x, y)
        assert err.value.field == field


@pytest.mark.parametrize("z,x,y", [(2, 1, 1), (2, 0, 0), (2, 3, 2), (1, 0, 0), (1, 1, 1), (0, 0, 0)])
def test_height_tiles_are_the_cells_of_the_zooms_overview(files, tms, pool, z, x, y):
    with pool.reader(files["dem"], tms) as reader:
        tile = height_tile(reader, z, x, y)
    assert tile.shape == (258, 258) and tile.dtype == np.dtype("<f4")
    # height_zoom 2 is the DEM itself; zoom 1 its 2× AVERAGE overview, zoom 0 the 4× one.
    ref = read_level(files["dem"], 2 - z, x * 256 - 1, y * 256 - 1, 258)[0]
    np.testing.assert_array_equal(tile, ref)  # NaN where the reference has NaN: nodata and beyond the edge
    assert np.isnan(tile[0]).all() and np.isnan(tile[:, 0]).all() if (x, y) == (0, 0) else True
    if (z, x, y) == (2, 3, 2):  # the south-east tile: its outer border is beyond the DEM
        assert np.isnan(tile[-1]).all() and np.isnan(tile[:, -1]).all() and np.isfinite(tile[1:-1, 1:-1]).all()


def test_a_height_tile_finer_than_the_dem_repeats_cells(files, tms, pool):
    with pool.reader(files["dem"], tms) as reader:
        tile = height_tile(reader, 3, 2, 1)  # 0.5 m pixels: cols 511.5.. of the DEM, rows 255.5..
    z = dem_array()
    centres_x = (2 * 256 - 1 + np.arange(258) + 0.5) * 0.5
    centres_y = (256 - 1 + np.arange(258) + 0.5) * 0.5
    np.testing.assert_array_equal(tile, z[np.floor(centres_y).astype(int)][:, np.floor(centres_x).astype(int)])


def decode(data):
    with MemoryFile(data) as mem, mem.open() as src:
        return src.read()


@pytest.mark.parametrize("z,x,y", [(3, 0, 0), (3, 7, 5), (2, 1, 1), (1, 0, 0)])
def test_ortho_tiles_are_the_cogs_pixels_with_its_mask_as_alpha(files, tms, pool, z, x, y):
    with pool.reader(files["ortho"], tms) as reader:
        png = decode(image_tile(reader, z, x, y, "png"))
    ref = read_level(files["ortho"], 3 - z, x * 256, y * 256, 256, fill=0, masked=True)
    alpha = np.where(np.ma.getmaskarray(ref)[0], 0, 255)
    assert png.shape == (4, 256, 256)
    np.testing.assert_array_equal(png[3], alpha)
    np.testing.assert_array_equal(png[:3][:, alpha > 0], ref.data[:, alpha > 0])
    if (z, x, y) == (3, 0, 0):
        assert (png[3] == 0).sum() == 50 * 60  # the masked corner is transparent


def test_jpeg_and_webp_tiles(files, tms, pool):
    with pool.reader(files["ortho"], tms) as reader:
        jpg, webp = image_tile(reader, 3, 1, 1, "jpg"), image_tile(reader, 3, 0, 0, "webp")
    assert jpg[:3] == b"\xff\xd8\xff" and decode(jpg).shape == (3, 256, 256)
    pixels = decode(webp)  # lossy, but the masked corner is transparent
    assert webp[8:12] == b"WEBP" and pixels.shape == (4, 256, 256)
    assert (pixels[3, :50, :60] == 0).all() and (pixels[3, 60:, 70:] == 255).all()
    with pool.reader(files["ortho"], tms) as reader, pytest.raises(NotFoundError) as err:
        image_tile(reader, 3, 1, 1, "gif")
    assert err.value.field == "format"


def test_a_tile_beyond_the_layers_data_is_transparent(files, tms, pool):
    with pool.reader(files["hill"], tms) as reader:
        corner = decode(image_tile(reader, 2, 1, 1, "png"))  # partly on the 400 × 300 image
        beyond = decode(image_tile(reader, 2, 3, 2, "png"))  # inside the matrix, off the image
    assert (corner[3, :300 - 256, :400 - 256] == 255).all() and (corner[3, 300 - 256:] == 0).all()
    assert beyond.shape == (4, 256, 256) and (beyond[3] == 0).all()


def test_a_mars_dem_in_its_own_crs(tmp_path, pool):
    with rasterio.open(GALE) as src:
        z = src.read(1, masked=True).filled(np.nan).astype("float32")
        bounds, wkt = tuple(src.bounds), src.crs.to_wkt()
    global WEST, NORTH
    saved, (WEST, NORTH) = (WEST, NORTH), (bounds[0], bounds[3])
    try:
        path = cog(tmp_path / "gale.tif", z[None], 1.0, crs=wkt, nodata=np.nan)
    finally:
        WEST, NORTH = saved
    tms = tile_matrix_set(bounds, wkt, 1.0, 0.5)
    with pool.reader(path, tms) as reader:
        assert reader.crs == tms.rasterio_crs  # no reprojection
        tile = height_tile(reader, 1, 1, 1)  # the south-east tile at the DEM's own cells
    np.testing.assert_array_equal(tile, read_level(path, 0, 255, 255, 258)[0])
    assert np.isfinite(tile[1:337 - 255, 1:348 - 255]).all() and np.isnan(tile[337 - 255:]).all()


def test_concurrent_reads_share_the_pool_safely(files, tms):
    pool = ReaderPool(files=2, per_file=2)
    jobs = [(z, x, y) for z in (1, 2) for x in range(tms.matrix(z).matrixWidth)
            for y in range(tms.matrix(z).matrixHeight)] * 3

    def read(job):
        with pool.reader(files["dem"], tms) as reader:
            return job, height_tile(reader, *job).tobytes()

    serial = dict(read(j) for j in jobs)
    with ThreadPoolExecutor(8) as ex:
        for job, data in ex.map(read, jobs):
            assert data == serial[job]
    pool.close()


@pytest.mark.parametrize("name", ["gale_dem_isis3.cub", "ares4_marth_crater_lowres_isis3.cub", "gale_dem_pds3.IMG",
                                  "gale_pds4.xml"])
def test_the_tms_crs_is_the_prepared_cogs_for_every_format(tmp_path, name):
    """rio-tiler warps unless the dataset's CRS equals the TMS's: a COG written with the terrain's CRS must."""
    import wits

    terrain = wits.Terrain.open(shared.FORMATS / name)
    tms = tile_matrix_set(terrain.bounds, terrain.crs, terrain.cell_size)
    path = cog(tmp_path / "c.tif", np.zeros((1, 8, 8), "float32"), terrain.cell_size, crs=terrain.crs)
    with rasterio.open(path) as src:
        assert src.crs == tms.rasterio_crs
    from wits.terrain.crs import body_of

    assert body_of(rasterio.crs.CRS.from_wkt(tms.geographic_crs.to_wkt())) == "Mars"  # lon/lat on Mars
