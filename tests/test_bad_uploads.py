"""A corpus of broken uploads, made here: each is refused with a clear 4xx, and leaves nothing behind.

After every refusal the server still answers, the terrain list is as long as before, and the data
directory (terrain files, caches, incoming spool, the server's temporary folder) holds exactly the
files it held before. Filenames of uploads never steer where anything is stored.
"""
import io
import os
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

rasterio = pytest.importorskip("rasterio")
from affine import Affine  # noqa: E402
from rasterio.io import MemoryFile  # noqa: E402

from server import Server  # noqa: E402

MARS_EQC = 'PROJCS["Mars EQC",GEOGCS["Mars",DATUM["Mars",SPHEROID["Mars",3396190,0]],PRIMEM["0",0],' \
           'UNIT["degree",0.0174532925199433]],PROJECTION["Equirectangular"],PARAMETER["standard_parallel_1",0],' \
           'PARAMETER["central_meridian",0],PARAMETER["false_easting",0],PARAMETER["false_northing",0],UNIT["metre",1]]'
NORTH_WEST = Affine(1, 0, 1000, 0, -1, 2000)
ROWS, COLS = 60, 80
HUGE = 1_000_000  # a header claiming 10^6 x 10^6 cells: 4 TB of float32


def heights(rows=ROWS, cols=COLS) -> np.ndarray:
    y, x = np.mgrid[0:rows, 0:cols]
    return (-2500 + 0.1 * x + 0.05 * y).astype(np.float32)


def raster(z, driver="GTiff", crs=MARS_EQC, transform=NORTH_WEST, **options) -> bytes:
    import warnings

    z = np.asarray(z)
    z = z[None] if z.ndim == 2 else z
    with warnings.catch_warnings(), MemoryFile() as mem:
        warnings.simplefilter("ignore", rasterio.errors.NotGeoreferencedWarning)  # some are meant to be bare
        with mem.open(driver=driver, width=z.shape[2], height=z.shape[1], count=z.shape[0], dtype=z.dtype,
                      crs=crs, transform=transform, **options) as dst:
            dst.write(z)
        return bytes(mem.read())


PDS3_LABEL = """PDS_VERSION_ID = PDS3
RECORD_TYPE = FIXED_LENGTH
RECORD_BYTES = {record}
FILE_RECORDS = {records}
LABEL_RECORDS = {label_records}
^IMAGE = {first}
OBJECT = IMAGE
  LINES = {rows}
  LINE_SAMPLES = {cols}
  BANDS = 1
  SAMPLE_TYPE = PC_REAL
  SAMPLE_BITS = 32
  UNIT = METER
END_OBJECT = IMAGE
OBJECT = IMAGE_MAP_PROJECTION
  MAP_PROJECTION_TYPE = "EQUIRECTANGULAR"
  A_AXIS_RADIUS = 3396.19 <KM>
  B_AXIS_RADIUS = 3396.19 <KM>
  C_AXIS_RADIUS = 3396.19 <KM>
  CENTER_LATITUDE = 0.0 <DEG>
  CENTER_LONGITUDE = 0.0 <DEG>
  POSITIVE_LONGITUDE_DIRECTION = "EAST"
  MAP_SCALE = 1.0 <METERS/PIXEL>
  LINE_PROJECTION_OFFSET = 2000.5 <PIXEL>
  SAMPLE_PROJECTION_OFFSET = -1000.5 <PIXEL>
END_OBJECT = IMAGE_MAP_PROJECTION
END
"""


def pds3(z, rows=None, cols=None) -> bytes:
    """A PDS3 image with its label attached; ``rows``/``cols`` let the label claim another size."""
    n, m = z.shape
    label_records = 8
    text = PDS3_LABEL.format(record=4 * m, records=label_records + n, label_records=label_records,
                             first=label_records + 1, rows=rows or n, cols=cols or m).replace("\n", "\r\n").encode()
    return text.ljust(label_records * 4 * m, b" ") + z.astype("<f4").tobytes()


def isis3(z) -> bytes:
    return raster(z, driver="ISIS3")


def isis3_claiming(rows, cols) -> bytes:
    cube = isis3(heights())
    claim = cube.replace(f"Samples = {COLS}".encode(), f"Samples = {cols}".encode(), 1)
    return claim.replace(f"Lines   = {ROWS}".encode(), f"Lines   = {rows}".encode(), 1)


def sparse_geotiff(tmp_path: Path, rows, cols, fill=None) -> bytes:
    """A valid tiled GeoTIFF whose tiles are (almost) all absent: tiny file, huge claimed grid."""
    path = tmp_path / f"sparse{rows}x{cols}.tif"
    with rasterio.open(path, "w", driver="GTiff", width=cols, height=rows, count=1, dtype="float32",
                       crs=MARS_EQC, transform=NORTH_WEST, tiled=True, blockxsize=8192, blockysize=8192,
                       SPARSE_OK=True, BIGTIFF="YES", compress="deflate", nodata=-32767) as dst:
        if fill is not None:
            dst.write(np.full((1, 16, 16), fill, np.float32), window=((0, 16), (0, 16)))
    return path.read_bytes()


def truncated(data: bytes, keep: float = 0.5) -> bytes:
    return data[: int(len(data) * keep)]


def zipped(data: bytes) -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as z:
        z.writestr("dem.tif", data)
    return out.getvalue()


def noise(rows=ROWS, cols=COLS) -> np.ndarray:  # incompressible, so half a file is half the cells
    return np.random.default_rng(7).normal(-2500, 10, (rows, cols)).astype(np.float32)


# name sent: (its bytes, made from tmp_path, and what the error message must say)
CORPUS = {
    "truncated.tif": (lambda tmp: truncated(raster(noise())), "truncated or corrupt"),
    "truncated.IMG": (lambda tmp: truncated(pds3(noise())), "truncated or corrupt|not a raster"),
    "truncated.cub": (lambda tmp: truncated(isis3(noise()), 0.9), "truncated or corrupt|not a raster"),
    "label_head.cub": (lambda tmp: isis3(noise())[:4000], "truncated or corrupt|not a raster"),
    "lying.IMG": (lambda tmp: pds3(noise(), rows=10 * ROWS, cols=10 * COLS), "truncated or corrupt|not a raster"),
    "huge.tif": (lambda tmp: sparse_geotiff(tmp, HUGE, HUGE, fill=1.0), "too large|cells"),
    "huge.IMG": (lambda tmp: pds3(noise(), rows=HUGE, cols=HUGE), "too large|cells|truncated or corrupt"),
    "huge.cub": (lambda tmp: isis3_claiming(HUGE, HUGE), "too large|cells|truncated or corrupt"),
    "empty.tif": (lambda tmp: b"", "not a raster"),
    "notes.tif": (lambda tmp: b"Drive notes, sol 1234: avoid the sand ripple to the north.\n" * 40, "not a raster"),
    "notes.txt": (lambda tmp: b"Drive notes\n", "unsupported file type"),
    "dem.zip": (lambda tmp: zipped(raster(heights())), "unsupported file type"),
    "zipped.tif": (lambda tmp: zipped(raster(heights())), "not a raster"),
    "photo.png": (lambda tmp: raster(np.random.default_rng(1).integers(0, 255, (3, 64, 64), dtype=np.uint8),
                                     driver="PNG", crs=None, transform=None), "not a DEM|image"),
    "grey.png": (lambda tmp: raster(np.arange(64 * 64, dtype=np.uint16).reshape(64, 64), driver="PNG", crs=None,
                                    transform=None), "not a DEM|no georeferencing"),
    "bare.tif": (lambda tmp: raster(heights(), crs=None, transform=None), "not a DEM|no georeferencing"),
    "nan.tif": (lambda tmp: raster(np.full((ROWS, COLS), np.nan, np.float32)), "no valid cell"),
    "nodata.tif": (lambda tmp: raster(np.full((ROWS, COLS), -32767, np.float32), nodata=-32767), "no valid cell"),
    # Over 16 M cells: streamed into the cache while read, so a refusal must remove what it streamed.
    "nan_big.tif": (lambda tmp: sparse_geotiff(tmp, 4200, 4200), "no valid cell"),
}
BAD_ORTHOS = {
    "notes.tif": lambda: b"not an image\n" * 50,
    "truncated.tif": lambda: truncated(raster(np.random.default_rng(2).integers(0, 255, (3, 120, 160), np.uint8),
                                              transform=Affine(0.5, 0, 1000, 0, -0.5, 2000))),
    "empty.tif": lambda: b"",
    "elsewhere.tif": lambda: raster(np.full((3, 20, 20), 90, np.uint8), transform=Affine(1, 0, 9e5, 0, -1, 9e5)),
    "ortho.txt": lambda: b"x",
}


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    root = tmp_path_factory.mktemp("bad-uploads")
    (root / "data").mkdir()
    (root / "tmp").mkdir()
    s = Server(root / "data", TMPDIR=str(root / "tmp"), CPL_TMPDIR=str(root / "tmp"), WITS_DEMO_PLAN="0")
    s.data_dir, s.tmp_dir = root / "data", root / "tmp"
    yield s
    s.stop()


def leftovers(server) -> set[str]:
    """Every file under the data directory and the server's temporary folder, but the database and log."""
    keep = {"server.log", "wits.db", "wits.db-wal", "wits.db-shm"}
    found = set()
    for top in (server.data_dir, server.tmp_dir):
        for folder, _dirs, files in os.walk(top):
            found |= {os.path.relpath(os.path.join(folder, f), top.parent) for f in files if f not in keep}
    return found


def terrain_rows(server) -> int:
    import sqlite3

    with sqlite3.connect(server.data_dir / "wits.db") as db:
        return db.execute("SELECT count(*) FROM terrains").fetchone()[0]


def refused(server, files: dict, field: str, says: str) -> dict:
    """Post ``files``; the refusal is a 4xx error body, and the server serves on unchanged."""
    import re

    with server.client() as c:
        before_files, before_rows = leftovers(server), terrain_rows(server)
        listed = len(c.get("/api/terrains").json())
        r = c.post("/api/terrains", data={"name": "bad"}, files=files)
        assert 400 <= r.status_code < 500, (r.status_code, r.text)
        error = r.json()["error"]
        assert set(error) >= {"code", "message", "field"} and error["field"] == field, error
        assert re.search(says, error["message"]), error["message"]
        for secret in ("Traceback", str(server.data_dir), "incoming", str(server.tmp_dir)):
            assert secret not in error["message"], error["message"]
        assert c.get("/api/health").status_code == 200
        assert c.get("/api/plans").status_code == 200 and len(c.get("/api/terrains").json()) == listed
    assert leftovers(server) == before_files
    assert terrain_rows(server) == before_rows
    return error


@pytest.mark.parametrize("name", CORPUS)
def test_a_broken_dem_is_refused_and_leaves_nothing(server, tmp_path, name):
    make, says = CORPUS[name]
    data = make(tmp_path)
    t0 = time.monotonic()
    error = refused(server, {"dem": (name, data)}, "dem", says)
    assert time.monotonic() - t0 < 20
    if "unsupported" not in says:
        assert name in error["message"]


def peak_memory_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as status:
        return next(int(line.split()[1]) for line in status if line.startswith("VmHWM")) / 1024


@pytest.mark.parametrize("name", ["huge.tif", "huge.IMG", "huge.cub"])
def test_a_header_claiming_a_trillion_cells_is_refused_at_once(server, tmp_path, name):
    make, says = CORPUS[name]
    data = make(tmp_path)
    assert len(data) < 2_000_000
    peak = peak_memory_mb(server.proc.pid)
    t0 = time.monotonic()
    refused(server, {"dem": (name, data)}, "dem", says)
    assert time.monotonic() - t0 < 10.0  # not read: reading the claimed cells would take hours
    assert peak_memory_mb(server.proc.pid) - peak < 200


def good_dem() -> bytes:
    return raster(heights())


@pytest.mark.parametrize("name", BAD_ORTHOS)
def test_a_bad_ortho_with_a_good_dem_is_refused_and_keeps_neither(server, name):
    says = "unsupported file type" if name.endswith(".txt") else name
    refused(server, {"dem": ("good.tif", good_dem()), "ortho": (name, BAD_ORTHOS[name]())}, "ortho", says)


def test_a_bad_ortho_with_a_big_streamed_dem_leaves_no_cache(server, tmp_path):
    big = sparse_geotiff(tmp_path, 4200, 4200, fill=-2500.0)  # over 16 M cells: memory-mapped from the cache
    refused(server, {"dem": ("big.tif", big), "ortho": ("notes.tif", b"not an image\n" * 50)}, "ortho", "notes.tif")


def test_uploaded_filenames_do_not_steer_where_files_are_kept(server, tmp_path):
    names = ["../../evil.tif", "/tmp/wits-evil/abs.tif", "..\\..\\win.tif", "sub/../../../x.tif", "%2e%2e%2fenc.tif"]
    with server.client() as c:
        for i, name in enumerate(names):
            dem = raster(heights() + i)  # distinct contents: distinct stored files
            r = c.post("/api/terrains", data={"name": f"odd name {i}"}, files={"dem": (name, dem)})
            assert r.status_code == 201, r.text
    stored = os.listdir(server.data_dir / "terrains")
    assert all(len(f) == 64 + 4 and f.endswith(".tif") for f in stored), stored
    assert not Path("/tmp/wits-evil").exists()
    everywhere = [f for top in (server.data_dir.parent.parent, server.data_dir)
                  for _folder, _dirs, files in os.walk(top) for f in files]
    assert not any(key in f for f in everywhere for key in ("evil", "abs.tif", "win.tif", "enc.tif"))


def test_a_good_upload_still_works_after_the_corpus(server):
    with server.client() as c:
        r = c.post("/api/terrains", data={"name": "fine"}, files={"dem": ("fine.IMG", pds3(heights()))})
        assert r.status_code == 201, r.text
        assert r.json()["info"]["shape"] == [ROWS, COLS]


def test_a_big_dem_is_validated_in_a_scratch_cache_and_then_served(server, tmp_path):
    big = sparse_geotiff(tmp_path, 4200, 4200, fill=-2500.0)  # 16 x 16 valid cells at the north-west corner
    with server.client() as c:
        r = c.post("/api/terrains", data={"name": "big"}, files={"dem": ("big.tif", big)})
        assert r.status_code == 201, r.text
        info = r.json()["info"]
        assert info["shape"] == [4200, 4200] and info["z_range"] == [-2500.0, -2500.0]
        assert info["valid_fraction"] == pytest.approx(256 / 4200 ** 2)
        heights_ = c.get(f"/api/terrains/{r.json()['id']}/heights")
        assert heights_.status_code == 200
    assert os.listdir(server.data_dir / "incoming") == []
