"""Hostile terrain files (issue 23), made here, each through upload and through registration.

A VRT in every disguise (its content, whatever the name and case), labels whose data file climbs out
(``../``, an absolute path, ``/vsi…``), a ``/vsicurl/`` source aimed at a loopback listener, and header
bombs (sparse tiles as DEM and as ortho, PNG/JPEG that claim more than a flat image may hold). Each
is a 4xx naming the file, the listener receives nothing, the server's peak memory stays within a bound,
no record and no file is left, and nothing of the server's environment comes back.
"""
import socket
import threading
import time

import numpy as np
import pytest
import rasterio
from affine import Affine

from server import Server
from test_bad_uploads import MARS_EQC, NORTH_WEST, PDS3_LABEL, heights, leftovers, peak_memory_mb, raster, terrain_rows

TOKEN = "hostile-test-bootstrap-token"
OUT = "../" * 12  # from any folder of the test up to /


class Listener:
    """A loopback TCP listener that records every connection it is sent (SSRF canary)."""

    def __init__(self):
        self.sock = socket.create_server(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        self.hits: list[bytes] = []
        threading.Thread(target=self._run, daemon=True).start()

    def _run(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            conn.settimeout(1.0)
            try:
                self.hits.append(conn.recv(1024))
            except OSError:
                self.hits.append(b"")
            conn.close()


def vrt(source: str, raw: bool = True) -> bytes:
    """A one-band Byte VRT over NORTH_WEST whose pixels come from ``source``."""
    band = (f'<VRTRasterBand dataType="Byte" band="1" subClass="VRTRawRasterBand"><SourceFilename relativetoVRT="0">'
            f'{source}</SourceFilename><ImageOffset>0</ImageOffset><PixelOffset>1</PixelOffset>'
            f'<LineOffset>64</LineOffset></VRTRasterBand>' if raw else
            f'<VRTRasterBand dataType="Byte" band="1"><SimpleSource><SourceFilename relativeToVRT="0">{source}'
            f'</SourceFilename><SourceBand>1</SourceBand></SimpleSource></VRTRasterBand>')
    return (f'<VRTDataset rasterXSize="64" rasterYSize="8"><SRS>{MARS_EQC}</SRS>'
            f'<GeoTransform>1000, 1, 0, 2000, 0, -1</GeoTransform>{band}</VRTDataset>').encode()


def pds3_pointing(target: str) -> bytes:
    """A PDS3 label (8-bit, 8 x 64) whose ^IMAGE is another file."""
    text = PDS3_LABEL.format(record=64, records=8, label_records=1, first=f'"{target}"', rows=8, cols=64)
    return text.replace("PC_REAL", "UNSIGNED_INTEGER").replace("SAMPLE_BITS = 32", "SAMPLE_BITS = 8").encode()


def gdal_label(tmp, driver: str, suffix: str, target: str) -> bytes:
    """An ISIS3 (``^Core``) or PDS4 (``file_name``) detached label written by GDAL, pointed at ``target``."""
    path = tmp / f"made-{driver}{suffix}"
    with rasterio.open(path, "w", driver=driver, width=64, height=8, count=1, dtype="uint8", crs=MARS_EQC,
                       transform=NORTH_WEST, **({"DATA_LOCATION": "EXTERNAL"} if driver == "ISIS3" else {})) as d:
        d.write(np.full((1, 8, 64), 7, np.uint8))
    text = path.read_text()
    data = f"made-{driver}.{'cub' if driver == 'ISIS3' else 'img'}"
    text = text.replace(f"^Core     = {data}", f"^Core     = {target}") if driver == "ISIS3" else \
        text.replace(f"<file_name>{data}</file_name>", f"<file_name>{target}</file_name>")
    assert target in text
    return text.replace(f"^History  = made-{driver}.History.IsisCube", "").encode()


def sparse(tmp, rows, cols, count=1, dtype="float32", block=4096) -> bytes:
    path = tmp / f"sparse-{rows}-{cols}-{count}.tif"
    with rasterio.open(path, "w", driver="GTiff", width=cols, height=rows, count=count, dtype=dtype, crs=MARS_EQC,
                       transform=Affine(0.001, 0, 1000, 0, -0.001, 2000) if count == 3 else NORTH_WEST, tiled=True,
                       blockxsize=block, blockysize=block, SPARSE_OK=True, BIGTIFF="YES", compress="deflate") as d:
        d.write(np.full((count, 16, 16), 9, dtype), window=((0, 16), (0, 16)))
    return path.read_bytes()


def flat(tmp, driver: str, side: int) -> bytes:
    """A PNG/JPEG of ``side``² grey zeros: small on disk, ``side``² bytes once decoded."""
    path = tmp / f"flat.{driver.lower()}"
    with rasterio.open(path, "w", driver=driver, width=side, height=side, count=1, dtype="uint8") as d:
        for r0 in range(0, side, 2048):
            d.write(np.zeros((1, min(2048, side - r0), side), np.uint8), window=((r0, min(side, r0 + 2048)), (0, side)))
    return path.read_bytes()


def hostile(tmp, port: int) -> dict:
    """name -> (field, bytes, what the message says); names of every case, in upper and lower case."""
    curl = f"/vsicurl/http://127.0.0.1:{port}/dem.tif"
    cases = {}
    for name in ("environ.tif", "ENVIRON.TIF", "environ.IMG", "environ.img", "environ.cub", "environ.jp2",
                 "environ.lbl", "environ.xml", "ENVIRON.LBL"):
        cases[f"dem-{name}"] = ("dem", vrt("/proc/self/environ"), "XML|VRT")
        cases[f"ortho-{name}"] = ("ortho", vrt("/proc/self/environ"), "XML|VRT")
    for name in ("curl.tif", "curl.IMG", "curl.jp2", "curl.xml"):
        cases[f"dem-{name}"] = ("dem", vrt(curl, raw=False), "XML|VRT")
        cases[f"ortho-{name}"] = ("ortho", vrt(curl, raw=False), "XML|VRT")
    for tag, target in (("up", OUT + "etc/passwd"), ("abs", "/etc/passwd"), ("curl", curl), ("mem", "/vsimem/x.img")):
        cases[f"dem-pds3-{tag}.IMG"] = ("dem", pds3_pointing(target), "outside its own folder")
        cases[f"dem-isis3-{tag}.cub"] = ("dem", gdal_label(tmp, "ISIS3", ".lbl", target), "outside its own folder")
        cases[f"dem-pds4-{tag}.img"] = ("dem", gdal_label(tmp, "PDS4", ".xml", target), "outside its own folder")
    cases["dem-sparse.tif"] = ("dem", sparse(tmp, 50_000, 50_000), "too large")  # 2.5e9 cells, 10 GB to stream
    cases["ortho-sparse.tif"] = ("ortho", sparse(tmp, 1_000_000, 1_000_000, 3, "uint8"), "too large")
    return cases


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    root = tmp_path_factory.mktemp("hostile")
    for sub in ("data", "tmp", "roots/sub", "made"):
        (root / sub).mkdir(parents=True)
    listener = Listener()
    s = Server(root / "data", token=TOKEN, TMPDIR=str(root / "tmp"), CPL_TMPDIR=str(root / "tmp"),
               WITS_TERRAIN_ROOTS=str(root / "roots"), WITS_DEMO_PLAN="0")
    s.data_dir, s.tmp_dir, s.roots = root / "data", root / "tmp", root / "roots"
    (s.roots / "good.tif").write_bytes(raster(heights()))
    with s.client() as c:  # the app and GDAL are loaded before the first peak is taken
        assert c.post("/api/terrains", data={"name": "warm"}, files={"dem": ("warm.tif", raster(heights() + 1))}).status_code == 201
    yield s, listener, hostile(root / "made", listener.port)
    s.stop()


def refused(server, listener, send, field: str, name: str, says: str):
    """``send(client)`` is answered by a 4xx naming ``name``; nothing is recorded, left, leaked or requested."""
    import re

    before_files, before_rows = leftovers(server), terrain_rows(server)
    peak = peak_memory_mb(server.proc.pid)
    with server.client() as c:
        r = send(c)
        assert 400 <= r.status_code < 500, (name, r.status_code, r.text[:300])
        error = r.json()["error"]
        assert error["field"] == field and name in error["message"], (name, error)
        assert re.search(says, error["message"]), (name, error["message"])
        assert TOKEN not in r.text and "WITS_" not in r.text and str(server.data_dir) not in r.text
    time.sleep(0.3)  # a request the server sent would have reached the listener by now
    assert listener.hits == [], (name, listener.hits[:1])
    assert peak_memory_mb(server.proc.pid) - peak < 200, name
    assert terrain_rows(server) == before_rows, name
    assert leftovers(server) == before_files, name


def test_every_hostile_file_is_refused_as_an_upload(world):
    server, listener, cases = world
    good = raster(heights())
    for key, (field, data, says) in cases.items():
        name = key.split("-", 1)[1]
        if name.rsplit(".", 1)[-1].lower() in ("lbl", "xml"):
            continue  # no upload of those types at all (415-like 422 on the suffix)
        files = {"dem": (name, data)} if field == "dem" else {"dem": ("good.tif", good), "ortho": (name, data)}
        refused(server, listener, lambda c: c.post("/api/terrains", data={"name": "bad"}, files=files, timeout=30),
                field, name, says)


def test_every_hostile_file_is_refused_when_registered(world):
    server, listener, cases = world
    for key, (field, data, says) in cases.items():
        name = key.split("-", 1)[1]
        path = server.roots / "sub" / name
        path.write_bytes(data)
        body = {"name": "bad", "dem": str(path)} if field == "dem" else \
            {"name": "bad", "dem": str(server.roots / "good.tif"), "ortho": str(path)}
        refused(server, listener, lambda c: c.post("/api/terrains/register", json=body, timeout=30), field, name, says)
        path.unlink()


def test_flat_image_bombs_with_a_world_file_are_refused_when_registered(world):
    """PNG/JPEG have no tiles and no overviews: any read decodes them whole, so they are capped low."""
    server, listener, _ = world
    made = server.roots.parent / "made"
    for driver, suffix, world_suffix, side in (("PNG", ".png", ".pgw", 20_000), ("JPEG", ".jpg", ".jgw", 12_000)):
        path = server.roots / f"bomb{suffix}"
        path.write_bytes(flat(made, driver, side))
        path.with_suffix(world_suffix).write_text("0.004\n0\n0\n-0.004\n1000.002\n1999.998\n")  # over the DEM
        body = {"name": "bad", "dem": str(server.roots / "good.tif"), "ortho": str(path)}
        refused(server, listener, lambda c: c.post("/api/terrains/register", json=body, timeout=30), "ortho",
                path.name, "too large")


def test_the_real_samples_still_open_and_a_label_beside_its_data_is_accepted(world):
    server, _, _ = world
    from shared import DATA

    with server.client() as c:
        for sample in ("gale_dem_pds3.IMG", "gale_dem_isis3.cub"):
            r = c.post("/api/terrains", data={"name": sample}, files={"dem": (sample, (DATA / "formats" / sample).read_bytes())})
            assert r.status_code == 201, r.text
        for label in ("gale_pds4.xml",):
            for f in ("gale_pds4.xml", "gale_pds4.img"):
                (server.roots / f).write_bytes((DATA / "formats" / f).read_bytes())
            r = c.post("/api/terrains/register", json={"name": "pds4", "dem": str(server.roots / label)})
            assert r.status_code == 202, r.text
