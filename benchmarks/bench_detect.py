"""Hazard-detection benchmark (`make bench`): wits.detect_hazards on a 2048 x 2048 DEM for m2020.

The synthetic Mars terrain (fractal ground, craters, rocks) at 0.1 m cells, 204.8 m a side. Median
of 5 runs after a warm-up, beside baselines from the same run over the same grid: one float64
scipy.ndimage.uniform_filter pass with the rover-sized window (the detection's unit of work: its
plane fit takes four such box means, plus a max and a min filter for the step, the per-cell solve
and the region labelling; it runs them on 512² tiles, which keeps the filters in cache) and one
np.gradient (the cheapest slope map there is). Target: under 3 s.
"""
from __future__ import annotations

import statistics
import time

import numpy as np
from scipy.ndimage import uniform_filter

import wits
from wits.detect.thresholds import Thresholds, window_cells


def timed(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times


def main() -> None:
    terrain = wits.Terrain.synthetic(seed=1, size_m=204.8, cell_size=0.1)
    rover = wits.rovers.get("m2020")
    rows, cols = terrain.shape
    found = wits.detect_hazards(terrain, rover)  # warm-up
    med, runs = timed(lambda: wits.detect_hazards(terrain, rover))
    window = window_cells(Thresholds.for_rover(rover).window_m, terrain.cell_size)
    z = np.asarray(terrain.z, dtype=np.float64)
    one_pass, _ = timed(lambda: uniform_filter(z, size=window, mode="constant"))
    gradient, _ = timed(lambda: np.gradient(z, terrain.cell_size))
    kinds = {k: sum(s.kind == k for s in found) for k in ("rock", "step", "slope", "rough")}
    print(f"detect_hazards {rows}x{cols} : {med:6.3f} s  (median of 5; runs {min(runs):.3f}-{max(runs):.3f} s; "
          f"target < 3 s; {len(found)} suggestions {kinds})")
    print(f"  baseline uniform_filter : {one_pass:6.3f} s  (one {window}x{window} float64 box mean of the grid) "
          f"-> detection costs {med / one_pass:.1f} passes, {med / (rows * cols) * 1e9:.0f} ns a cell")
    print(f"  baseline np.gradient    : {gradient:6.3f} s  (slope alone, no window) -> detection is "
          f"{med / gradient:.0f}x")


if __name__ == "__main__":
    main()
