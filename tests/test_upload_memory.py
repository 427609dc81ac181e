"""A big browser upload streams to disk: the server's own (anonymous) memory stays flat while a
~270 MB DEM arrives, is stored and validated, and the terrain is then prepared in the background.

Anonymous memory (``RssAnon``) is what the process itself holds; the memory-mapped DEM cache is
file-backed and counts only as page cache, which the kernel reclaims, so it is not measured here.
"""
import threading
import time

import numpy as np
import pytest

from server import Server

ROWS = COLS = 8192          # 67 M float32 cells: 268 MB, above the 16 M cells that are memory-mapped
# Measured here: +125 MB while the upload arrives and is validated (GDAL's 64 MB block cache of the
# streamed DEM among it), then +200 MB more at the peak of its background preparation (GDAL's 64 MB
# cache again, a half-resolution pyramid level of 67 MB, row blocks). Each phase stays below the
# 268 MB that holding the grid would take by itself.
UPLOAD_GROWTH_MB, PREPARE_GROWTH_MB = 192, 256


def rss_anon_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("RssAnon:"):
                return int(line.split()[1]) / 1024
    raise RuntimeError("no RssAnon in /proc/<pid>/status")


class Sampler(threading.Thread):
    """Peak anonymous memory of a process, sampled every 20 ms until stopped."""

    def __init__(self, pid):
        super().__init__(daemon=True)
        self.pid, self.peak, self.done = pid, 0.0, threading.Event()

    def run(self):
        while not self.done.is_set():
            self.peak = max(self.peak, rss_anon_mb(self.pid))
            time.sleep(0.02)


@pytest.fixture(scope="module")
def big_dem(tmp_path_factory):
    import rasterio
    from rasterio.transform import from_origin

    path = tmp_path_factory.mktemp("big-upload") / "big.tif"
    profile = dict(driver="GTiff", width=COLS, height=ROWS, count=1, dtype="float32", crs="EPSG:32633",
                   transform=from_origin(500000, 4100000, 1.0, 1.0), tiled=True, blockxsize=512, blockysize=512)
    x = np.arange(COLS, dtype=np.float32)
    with rasterio.open(path, "w", **profile) as dst:  # uncompressed: the upload is as big as the grid
        for r0 in range(0, ROWS, 512):
            y = (r0 + np.arange(512, dtype=np.float32))[:, None]
            dst.write((3 * np.sin(x / 97) * np.cos(y / 53)).astype(np.float32), 1, window=((r0, r0 + 512), (0, COLS)))
    return path


def test_a_big_upload_keeps_the_servers_memory_flat(tmp_path, big_dem):
    server = Server(tmp_path, WITS_MAX_UPLOAD_MB="1024")
    try:
        with server.client() as c:
            c.get("/api/terrains").raise_for_status()  # the app and its imports are loaded
            time.sleep(1.0)
            before = rss_anon_mb(server.proc.pid)
            sampler = Sampler(server.proc.pid)
            sampler.start()
            with open(big_dem, "rb") as f:
                r = c.post("/api/terrains", data={"name": "big"}, files={"dem": ("big.tif", f)}, timeout=600)
            assert r.status_code == 201, r.text
            upload_peak = sampler.peak
            terrain = r.json()
            assert terrain["info"]["shape"] == [ROWS, COLS]
            deadline = time.monotonic() + 600
            while terrain["status"] == "preparing" and time.monotonic() < deadline:
                time.sleep(0.2)
                terrain = c.get(f"/api/terrains/{terrain['id']}").json()
            sampler.done.set()
            sampler.join()
            assert terrain["status"] == "ready", terrain
        assert upload_peak - before < UPLOAD_GROWTH_MB, f"the upload grew the server by {upload_peak - before:.0f} MB"
        growth = sampler.peak - upload_peak
        print(f"RssAnon {before:.0f} MB before, peak {upload_peak:.0f} MB during the upload, "
              f"{sampler.peak:.0f} MB with the preparation")
        assert growth < PREPARE_GROWTH_MB, f"preparing grew the server by {growth:.0f} MB for a 268 MB DEM"
    finally:
        server.stop()
