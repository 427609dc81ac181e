"""Mission-scale terrain benchmark (`make bench`, issue 11) on the HiRISE-class set of
benchmarks/mission_data.py (8192 × 16384 DEM at 1 m, 32768 × 65536 JPEG COG ortho at 0.25 m),
generated once and kept in ``$WITS_BENCH_DATA`` (default ~/.cache/wits/bench-mission).

1. Registration: ``wits terrain add dem.tif --ortho ortho.tif`` in a fresh data directory (local
   mode, the files referenced in place), wall time; baseline in the same run: GDAL's own COG
   conversion of the same ortho (``rasterio.shutil.copy(..., driver="COG")``, JPEG).
2. Tiles: a real server on loopback; 200 random ortho tiles at the native zoom and 100 height
   tiles at the DEM's zoom, each requested once on a fresh server (cold) and then again (warm),
   p50/p95; baseline: a plain rasterio windowed read of the same tile window (256² out of the
   prepared COG), cold (dataset opened for the read) and warm (dataset kept open).
3. The browser (benchmarks/bench_mission_web.py): plan open → first overhead frame, zoom to native
   resolution, panning frame rate, server RSS with 5 sessions panning, 3D triangles and frame rate.
"""
from __future__ import annotations

import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))

import mission_data  # noqa: E402
from server import Server  # noqa: E402

SCRATCH = Path(os.environ.get("WITS_BENCH_DIR", Path(tempfile.gettempdir()) / "wits-bench"))


def pct(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


def ms(values) -> str:
    return f"p50 {1000 * statistics.median(values):.1f} ms, p95 {1000 * pct(values, 0.95):.1f} ms"


def gdal_cog_baseline(ortho: Path, out: Path) -> float:
    import rasterio
    import rasterio.shutil

    out.unlink(missing_ok=True)
    t0 = time.perf_counter()
    with rasterio.Env(GDAL_NUM_THREADS="ALL_CPUS", GDAL_CACHEMAX=512 << 20):
        rasterio.shutil.copy(ortho, out, driver="COG", COMPRESS="JPEG", QUALITY=85, BLOCKSIZE=512,
                             BIGTIFF="YES")
    seconds = time.perf_counter() - t0
    out.unlink()
    return seconds


def register(data: Path, data_dir: Path) -> float:
    env = {**os.environ, "WITS_DATA_DIR": str(data_dir), "WITS_TERRAIN_ROOTS": str(data)}
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "wits.cli", "terrain", "add", str(data / "dem.tif"), "--ortho",
                    str(data / "ortho.tif"), "--name", "HiRISE-class test set"], env=env, check=True,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def tile_urls(terrain: dict, rng: random.Random) -> tuple[list, list]:
    """(ortho tiles at maxzoom, height tiles at height_zoom) as (url, z, x, y), spread over the terrain."""
    tiles = terrain["tiles"]
    west, south, east, north = terrain["info"]["bounds"]
    cell = terrain["info"]["cell_size"][0]

    def pick(z, n, template, **fields):
        res = cell * 2 ** (tiles["height_zoom"] - z)
        cols, rows = int((east - west) / (256 * res)), int((north - south) / (256 * res))
        out = []
        for _ in range(n):
            x, y = rng.randrange(cols), rng.randrange(rows)
            out.append((template.format(z=z, x=x, y=y, **fields), z, x, y))
        return out

    layer = "ortho" if "ortho" in tiles["layers"] else "hillshade"
    image = pick(tiles["maxzoom"], 200, tiles["image"], layer=layer, format=tiles["formats"][layer])
    heights = pick(tiles["height_zoom"], 100, tiles["heights"])
    return image, heights


def fetch_all(client, urls) -> list[float]:
    times = []
    for url, *_ in urls:
        t0 = time.perf_counter()
        r = client.get(url)
        times.append(time.perf_counter() - t0)
        assert r.status_code == 200, f"{url}: {r.status_code} {r.text[:200]}"
    return times


def rasterio_baseline(path: Path, urls, res: float, origin) -> tuple[list, list]:
    """The same 256² windows read by rasterio from ``path``: opened per read (cold), and kept open."""
    import rasterio
    from rasterio.windows import from_bounds

    def window_of(z, x, y, ds):
        left, top = origin[0] + x * 256 * res, origin[1] - y * 256 * res
        return from_bounds(left, top - 256 * res, left + 256 * res, top, ds.transform)

    cold, warm = [], []
    for _, z, x, y in urls:
        t0 = time.perf_counter()
        with rasterio.open(path) as ds:
            ds.read(window=window_of(z, x, y, ds), out_shape=(ds.count, 256, 256), boundless=True)
        cold.append(time.perf_counter() - t0)
    with rasterio.open(path) as ds:
        for _, z, x, y in urls:
            t0 = time.perf_counter()
            ds.read(window=window_of(z, x, y, ds), out_shape=(ds.count, 256, 256), boundless=True)
            warm.append(time.perf_counter() - t0)
    return cold, warm


def main() -> int:
    SCRATCH.mkdir(parents=True, exist_ok=True)
    print("mission-scale terrain (issue 11)")
    data = mission_data.ensure(log=print)
    reuse = os.environ.get("WITS_BENCH_REUSE")  # a data dir registered before: tiles only
    if reuse:
        data_dir = Path(reuse)
        print(f"  registration skipped: reusing {data_dir}")
    else:
        data_dir = Path(tempfile.mkdtemp(prefix="mission-", dir=SCRATCH))
        baseline = gdal_cog_baseline(data / "ortho.tif", SCRATCH / "gdal-cog-baseline.tif")
        seconds = register(data, data_dir)
        print(f"  registration (DEM 8192x16384 + ortho 32768x65536): {seconds:.1f} s; GDAL COG conversion of "
              f"the same ortho: {baseline:.1f} s; ratio {seconds / baseline:.2f} (target <= 1.5)")

    rng = random.Random(7)
    server = Server(data_dir)
    try:
        with server.client() as c:
            terrain = [t for t in c.get("/api/terrains").json() if t["kind"] == "file"][0]
            image, heights = tile_urls(terrain, rng)
            cold_i, cold_h = fetch_all(c, image), fetch_all(c, heights)
            warm_i, warm_h = fetch_all(c, image), fetch_all(c, heights)
    finally:
        server.stop()
    tiles = terrain["tiles"]
    origin = (terrain["info"]["bounds"][0], terrain["info"]["bounds"][3])
    cell = terrain["info"]["cell_size"][0]
    prepared = data_dir / "tiles" / terrain["version"]
    ortho_path = prepared / "ortho.tif" if (prepared / "ortho.tif").exists() else data / "ortho.tif"
    b_cold_i, b_warm_i = rasterio_baseline(ortho_path, image, cell * 2 ** (tiles["height_zoom"] - tiles["maxzoom"]),
                                           origin)
    b_cold_h, b_warm_h = rasterio_baseline(prepared / "dem.tif", heights, cell, origin)
    print(f"  ortho tiles at zoom {tiles['maxzoom']} (native 0.25 m), 200 random: cold {ms(cold_i)}; "
          f"warm {ms(warm_i)} (targets p95 < 100 / < 10 ms)")
    print(f"    baseline, rasterio window read of the same tiles: opened per read {ms(b_cold_i)}; "
          f"kept open {ms(b_warm_i)}")
    print(f"  height tiles at zoom {tiles['height_zoom']} (1 m cells), 100 random: cold {ms(cold_h)}; "
          f"warm {ms(warm_h)}")
    print(f"    baseline, rasterio window read of the same tiles: opened per read {ms(b_cold_h)}; "
          f"kept open {ms(b_warm_h)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
