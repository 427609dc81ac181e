"""Tiles of a COG in S3 (a referenced ortho), through GDAL's /vsis3/ against moto's server on loopback."""
from test_s3 import BUCKET, s3  # noqa: F401  (the loopback S3 server with an ortho COG at ortho/o.tif)
from wits.terrain.tiles import ReaderPool, image_tile
from wits.terrain.tiling import tile_matrix_set

BOUNDS = (1000.0, 1970.0, 1040.0, 2000.0)  # the fixture's 320 × 240 ortho at 0.125 m (a DEM at 0.5 m)


def test_an_ortho_tile_from_s3_equals_the_local_files(s3, monkeypatch):  # noqa: F811
    from rasterio.crs import CRS
    from rasterio.io import MemoryFile

    env, folder, _client = s3
    tms = tile_matrix_set(BOUNDS, CRS.from_string("EPSG:32633").to_wkt(), 0.5, 0.125)
    for key, value in env.items():  # the server's environment: the standard AWS variables
        monkeypatch.setenv(key, value)
    pool = ReaderPool()
    tiles = {}
    for path in (f"/vsis3/{BUCKET}/ortho/o.tif", str(folder / "o.tif")):
        with pool.reader(path, tms) as reader:
            tiles[path] = [image_tile(reader, tms.maxzoom, x, 0, "png") for x in (0, 1)]
    remote, local = tiles.values()
    assert remote == local
    with MemoryFile(remote[1]) as mem, mem.open() as src:
        alpha = src.read(4)
    assert (alpha[:240, :320 - 256] == 255).all() and (alpha[:, 320 - 256:] == 0).all()  # the east edge
    pool.close()
