"""Tile latency, cold and warm (p50/p95), of wits.terrain.tiles against a plain rasterio window read.

    python benchmarks/bench_tiles.py [folder]      # the HiRISE-class set of benchmarks/mission_data.py

Height tiles come from an 8192² float32 COG (DEFLATE + floating-point predictor, 512² blocks,
AVERAGE overviews: what wits.terrain.prepare writes) cut from the set's DEM; image tiles from its
32768 × 65536 JPEG ortho COG. "Cold" is a tile read for the first time in the process (its blocks
not in GDAL's cache; the file already open, as the reader pool keeps it), "warm" the same tile
again. The baseline is ``rasterio``'s ``read(window=..., out_shape=...)`` of the same window on
an open dataset, for the same tiles; the tiles include encoding (PNG/JPEG) and the baseline not.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))


def float_cog(src_path: Path, out: Path, size: int = 8192) -> Path:
    """The north-west size² of the set's DEM as the COG wits prepares (made once)."""
    import rasterio
    import rasterio.shutil
    from rasterio.windows import Window

    if out.exists():
        return out
    with rasterio.open(src_path) as src:
        vrt = str(out) + ".stage.tif"
        profile = {**src.profile, "width": size, "height": size,
                   "transform": src.window_transform(Window(0, 0, size, size))}
        with rasterio.open(vrt, "w", **profile) as dst:
            for r0 in range(0, size, 1024):
                w = Window(0, r0, size, 1024)
                dst.write(src.read(1, window=w), 1, window=w)
    rasterio.shutil.copy(vrt, str(out) + ".part", driver="COG", COMPRESS="DEFLATE", PREDICTOR="FLOATING_POINT",
                         BLOCKSIZE=512, OVERVIEW_RESAMPLING="AVERAGE", NUM_THREADS="ALL_CPUS")
    Path(vrt).unlink()
    Path(str(out) + ".part").rename(out)
    return out


def percentiles(ms) -> str:
    return f"p50 {np.percentile(ms, 50):6.1f} ms  p95 {np.percentile(ms, 95):6.1f} ms  (n={len(ms)})"


def measure(path: str, tms, zooms, read_tile, n=60, seed=1):
    """(cold, warm, base_cold, base_warm) latencies in ms for n random tiles over ``zooms``."""
    import rasterio
    from rasterio.windows import Window

    from wits.terrain.tiles import ReaderPool

    rng = np.random.default_rng(seed)
    tiles = []
    for _ in range(n):
        z = int(rng.choice(zooms))
        m = tms.matrix(z)
        tiles.append((z, int(rng.integers(m.matrixWidth)), int(rng.integers(m.matrixHeight))))
    half = n // 2  # tiles of the first half for wits, the second for the baseline: both cold
    pool = ReaderPool()
    with pool.reader(path, tms) as r:  # opened once, as the server's pool keeps it
        cold, warm = [], []
        for t in tiles[:half]:
            t0 = time.perf_counter()
            read_tile(r, *t)
            cold.append(1e3 * (time.perf_counter() - t0))
            t0 = time.perf_counter()
            read_tile(r, *t)
            warm.append(1e3 * (time.perf_counter() - t0))
    base_cold, base_warm = [], []
    with rasterio.open(path) as src:
        res = abs(src.res[0])
        for z, x, y in tiles[half:]:
            b = tms.xy_bounds(x, y, z)
            window = Window((b.left - src.bounds.left) / res, (src.bounds.top - b.top) / res,
                            (b.right - b.left) / res, (b.top - b.bottom) / res)
            for out in (base_cold, base_warm):
                t0 = time.perf_counter()
                src.read(window=window, out_shape=(src.count, 256, 256), boundless=True)
                out.append(1e3 * (time.perf_counter() - t0))
    pool.close()
    return cold, warm, base_cold, base_warm


def served(folder: Path, dem: Path, log=print) -> None:
    """Through a real server: the 8192² DEM and the big ortho registered, tiles over HTTP.

    Cold is a tile's first request (read and encoded), warm the same request again (the
    process's encoded-tile cache); both include authentication and the record's look-up.
    """
    import tempfile

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from server import Server

    with tempfile.TemporaryDirectory() as data:
        srv = Server(Path(data), WITS_TERRAIN_ROOTS=str(folder))
        try:
            with srv.client() as c:
                t0 = time.perf_counter()
                tid = c.post("/api/terrains/register", json={"name": "bench", "dem": str(dem),
                                                             "ortho": str(folder / "ortho.tif")}).json()["id"]
                while (record := c.get(f"/api/terrains/{tid}").json())["status"] == "preparing":
                    time.sleep(1)
                log(f"served: registered and prepared in {time.perf_counter() - t0:.0f} s ({record['status']})")
                info, rng = record["tiles"], np.random.default_rng(2)
                tms = c.get(info["tms"]).json()["tileMatrices"]
                for name, template, extra in (("heights", info["heights"], {}),
                                              ("ortho jpg", info["image"], {"layer": "ortho", "format": "jpg"})):
                    top = info["height_zoom"] if name == "heights" else info["maxzoom"]
                    cold, warm = [], []
                    for _ in range(40):
                        m = tms[int(rng.integers(top + 1))]
                        path = template.format(z=m["id"], x=int(rng.integers(m["matrixWidth"])),
                                               y=int(rng.integers(m["matrixHeight"])), **extra)
                        for out in (cold, warm):
                            t0 = time.perf_counter()
                            assert c.get(path).status_code == 200
                            out.append(1e3 * (time.perf_counter() - t0))
                    log(f"  HTTP {name}: cold {percentiles(cold)}   warm {percentiles(warm)}")
        finally:
            srv.stop()


def main(argv) -> int:
    import rasterio

    from mission_data import ensure, folder_from_env
    from wits.terrain.tiles import height_tile, image_tile
    from wits.terrain.tiling import tile_matrix_set

    folder = ensure(Path(argv[1]) if len(argv) > 1 else folder_from_env())
    dem = float_cog(folder / "dem.tif", folder / "dem8192_cog.tif")
    with rasterio.open(dem) as d:
        dem_tms = tile_matrix_set(tuple(d.bounds), d.crs.to_wkt(), d.res[0])
    with rasterio.open(folder / "ortho.tif") as o, rasterio.open(folder / "dem.tif") as d:
        ortho_tms = tile_matrix_set(tuple(d.bounds), d.crs.to_wkt(), d.res[0], o.res[0])
    runs = [("heights 8192² float32 COG", str(dem), dem_tms, list(range(dem_tms.maxzoom + 1)), height_tile),
            ("ortho 32768×65536 JPEG COG, jpg", str(folder / "ortho.tif"), ortho_tms,
             list(range(ortho_tms.maxzoom + 1)), lambda r, z, x, y: image_tile(r, z, x, y, "jpg")),
            ("ortho, png", str(folder / "ortho.tif"), ortho_tms, list(range(ortho_tms.maxzoom + 1)),
             lambda r, z, x, y: image_tile(r, z, x, y, "png"))]
    for name, path, tms, zooms, read in runs:
        t0 = time.perf_counter()
        from wits.terrain.tiles import ReaderPool
        pool = ReaderPool()
        with pool.reader(path, tms):
            opened = 1e3 * (time.perf_counter() - t0)
        pool.close()
        cold, warm, base_cold, base_warm = measure(path, tms, zooms, read)
        print(f"{name}: open {opened:.1f} ms; zooms {zooms[0]}..{zooms[-1]}")
        print(f"  wits cold  {percentiles(cold)}     rasterio cold {percentiles(base_cold)}")
        print(f"  wits warm  {percentiles(warm)}     rasterio warm {percentiles(base_warm)}")
    served(folder, dem)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
