"""Big-DEM benchmark (`make bench`): open an 8192 x 8192 float32 DEM and serve its coarsest
level, with the time and the peak resident memory of a fresh process; then solve_poses on the
memory-mapped DEM against the same DEM held in memory, in the same run.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

N = 8192
WORK = Path(os.environ.get("WITS_BENCH_DIR", Path(tempfile.gettempdir()) / "wits-bench"))
DEM = WORK / f"dem_{N}.tif"


def make_dem():
    """An 8192² tiled float32 GeoTIFF (0.1 m cells), written in row blocks; kept for later runs."""
    import numpy as np
    import rasterio
    from affine import Affine
    from rasterio.windows import Window

    WORK.mkdir(parents=True, exist_ok=True)
    tmp = DEM.with_suffix(".part.tif")
    profile = {"driver": "GTiff", "width": N, "height": N, "count": 1, "dtype": "float32", "nodata": np.nan,
               "tiled": True, "blockxsize": 512, "blockysize": 512, "crs": "EPSG:32633",
               "transform": Affine.translation(500000.0, 4000000.0) @ Affine.scale(0.1, -0.1)}
    x = np.arange(N, dtype=np.float32) * 0.1
    with rasterio.open(tmp, "w", **profile) as dst:
        for r0 in range(0, N, 512):
            y = (r0 + np.arange(512, dtype=np.float32)[:, None]) * 0.1
            block = 2.0 * np.sin(x / 37.0) * np.cos(y / 23.0) + 0.3 * np.sin(x * 1.3 + y * 0.7)
            dst.write(block.astype(np.float32), 1, window=Window(0, r0, N, 512))
    os.replace(tmp, DEM)


def child_open(cache: str) -> dict:
    """In a fresh process: open (streams to the cache), coarsest level; time and peak RSS."""
    import resource

    import wits

    t0 = time.perf_counter()
    terrain = wits.Terrain.open(DEM, cache_dir=cache)
    t_open = time.perf_counter() - t0
    coarse = terrain.pyramid().coarsest()
    t_total = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return {"open_s": t_open, "coarsest_s": t_total, "coarsest_shape": list(coarse.shape), "peak_rss_mb": rss,
            "memory_mapped": not terrain.in_memory}


def child_solve(cache: str, in_memory: bool) -> dict:
    import resource
    import statistics

    import numpy as np

    import wits
    from wits.traverse.path import sample_path

    terrain = wits.Terrain.open(DEM, cache_dir=cache, memory_map=not in_memory)
    x0, y0, x1, y1 = terrain.bounds
    t = np.linspace(0.05, 0.95, 25)
    waypoints = np.column_stack([x0 + (x1 - x0) * t, y0 + (y1 - y0) * (0.5 + 0.4 * np.sin(6 * t))])
    length = np.hypot(*np.diff(waypoints, axis=0).T).sum()
    path = sample_path(waypoints, length / 999_999)
    rover = wits.rovers.get("m2020")
    wits.solve_poses(terrain, rover, path.x[:100], path.y[:100], path.heading_deg[:100])
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        wits.solve_poses(terrain, rover, path.x, path.y, path.heading_deg)
        times.append(time.perf_counter() - t0)
    return {"poses": int(path.x.size), "median_s": statistics.median(times),
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def child_safe_open(rounds: int = 60) -> dict:
    """Median time of ``untrusted.open_raster`` against a plain ``rasterio.open`` of the same file, alternated
    in one process (header only: open, shape, close), for the big DEM and the real PDS3/ISIS3/PDS4 samples."""
    import statistics

    import rasterio

    from wits.terrain.untrusted import open_raster

    formats = Path(__file__).resolve().parents[1] / "tests" / "data" / "formats"
    files = {"GeoTIFF 8192²": DEM, "PDS3": formats / "gale_dem_pds3.IMG", "ISIS3": formats / "gale_dem_isis3.cub",
             "PDS4": formats / "gale_pds4.xml"}
    out = {}
    for label, path in files.items():
        safe, plain = [], []
        for _ in range(rounds):
            for opener, times in ((lambda: open_raster(path, "dem"), safe), (lambda: rasterio.open(path), plain)):
                t0 = time.perf_counter()
                with opener() as ds:
                    ds.shape
                times.append(time.perf_counter() - t0)
        out[label] = (statistics.median(safe) * 1e3, statistics.median(plain) * 1e3)
    return out


def run_child(fn: str, *args) -> dict:
    code = f"import json, sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); import bench_terrain as b; " \
           f"print(json.dumps(b.{fn}(*{args!r})))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    if not DEM.exists():
        t0 = time.perf_counter()
        run_child("make_dem")
        print(f"made {DEM} in {time.perf_counter() - t0:.1f} s (kept for later runs)")
    with tempfile.TemporaryDirectory() as cache:
        first = run_child("child_open", cache)
        again = run_child("child_open", cache)
        print(f"open 8192² + coarsest level {tuple(first['coarsest_shape'])}: {first['coarsest_s']:.2f} s, "
              f"peak RSS {first['peak_rss_mb']:.0f} MB (first open, streams the cache; target < 2 s, < 400 MB)")
        print(f"  again, cache warm     : {again['coarsest_s']:.2f} s, peak RSS {again['peak_rss_mb']:.0f} MB")
        mapped = run_child("child_solve", cache, False)
        memory = run_child("child_solve", cache, True)
    rate_m, rate_i = mapped["poses"] / mapped["median_s"], memory["poses"] / memory["median_s"]
    print(f"solve_poses on the 8192² DEM, memory-mapped: {rate_m / 1e6:.2f} M poses/s "
          f"(peak RSS {mapped['peak_rss_mb']:.0f} MB)")
    print(f"  baseline, DEM in memory                  : {rate_i / 1e6:.2f} M poses/s "
          f"(peak RSS {memory['peak_rss_mb']:.0f} MB) -> mapped runs at {rate_m / rate_i:.2f}x")
    for label, (safe, plain) in run_child("child_safe_open").items():
        print(f"safe open of outside content, {label:13}: {safe:.2f} ms median (baseline rasterio.open "
              f"{plain:.2f} ms, {safe - plain:+.2f} ms)")


if __name__ == "__main__":
    main()
