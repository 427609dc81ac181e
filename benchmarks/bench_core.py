"""Core-engine benchmark: `make bench`. Prints each figure beside a baseline of the same run.

- solve_poses (small_angle and exact): 1,000,000 poses along a path on a 2048 x 2048 DEM,
  along a 25-waypoint route, against a naive per-pose Python loop through the same public API (timed on fewer poses).
- the small-angle kernel against a plain C loop of the same per-pose work (``wits.rover.c_loop``, compiled
  here with ``cc -O2``, called through ctypes on the same arrays, one thread; outputs checked equal first).
- classification of 100,000 samples against 10,000 hazards (heights filled from the terrain, the
  index, the margins and the classes), against a plain ``cKDTree`` build and ``query(k=1)`` of the
  same samples (target: at most 2x) and a brute-force numpy computation over every sample-hazard
  pair (timed on a hundredth of the samples).
Medians of repeated runs; the machine is noisy, so ratios matter more than absolutes.
"""
from __future__ import annotations

import statistics
import time

import numpy as np

import wits
from wits.rover.c_loop import compile_c_loop
from wits.rover.linkage import pack
from wits.rover.poses import kernel_args
from wits.rover.small_angle import solve_small_angle
from wits.traverse.hazards import FilledHazards, HazardIndex
from wits.traverse.path import sample_path
from wits.traverse.result import classify


def timed(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times


def drive(n, size):
    """About ``n`` samples along a 25-waypoint route across the terrain (docs/design.md §6 sampling)."""
    rng = np.random.default_rng(42)
    t = np.linspace(0.0, 1.0, 25)
    waypoints = np.column_stack([0.1 * size + 0.8 * size * t,
                                 0.5 * size + 0.3 * size * np.sin(5 * t) + rng.uniform(-5, 5, t.size)])
    length = np.hypot(*np.diff(waypoints, axis=0).T).sum()
    path = sample_path(waypoints, length / (n - 1))
    return path.x, path.y, path.heading_deg


def bench_poses(terrain, rover, size):
    x, y, h = drive(1_000_000, size)
    n = x.size
    wits.solve_poses(terrain, rover, x[:100], y[:100], h[:100], mode="small_angle")  # compile + cache
    wits.solve_poses(terrain, rover, x[:100], y[:100], h[:100], mode="exact")
    med, runs = timed(lambda: wits.solve_poses(terrain, rover, x, y, h, mode="small_angle"), 7)
    rate = n / med
    m = 2_000
    naive, _ = timed(lambda: [wits.solve_poses(terrain, rover, x[i], y[i], h[i]) for i in range(m)], 3)
    naive_rate = m / naive
    n_exact = 200_000
    med_exact, _ = timed(lambda: wits.solve_poses(terrain, rover, x[:n_exact], y[:n_exact], h[:n_exact],
                                                  mode="exact"), 3)
    print(f"solve_poses small_angle : {rate / 1e6:6.2f} M poses/s  (median of 7 runs of {n:,}; "
          f"runs {min(runs):.3f}-{max(runs):.3f} s; target >= 2 M/s)")
    print(f"  baseline naive loop   : {naive_rate / 1e3:6.2f} k poses/s  (one solve_poses call per pose, {m:,} poses)"
          f"  -> vectorised is {rate / naive_rate:,.0f}x faster")
    print(f"solve_poses exact       : {n_exact / med_exact / 1e6:6.2f} M poses/s  (median of 3 runs of {n_exact:,}; "
          f"{med_exact / n_exact * n / med:.1f}x the small-angle time per pose)")
    bench_c_loop(terrain, rover, x, y, h)


def bench_c_loop(terrain, rover, x, y, h, rounds=7):
    """The numba kernel and the plain C loop on the same arrays, alternating; M poses/s medians and their ratio."""
    n = x.size
    args = kernel_args(terrain, rover, pack(rover), x, y, np.radians(h))
    c_loop = compile_c_loop()  # cc -O2 into a temporary directory
    outs = [(np.empty((9, n)), np.empty((n, 6)), np.zeros(n, np.uint8)) for _ in range(2)]
    solve_small_angle(*args, *outs[0])
    c_loop(*args, *outs[1])
    for a, b in zip(*outs):
        a, b = a.astype(float), b.astype(float)
        assert np.array_equal(np.isnan(a), np.isnan(b)), "C loop and kernel disagree on which poses have numbers"
        diff = np.abs(a - b)[~np.isnan(a)]
        assert diff.size == 0 or diff.max() <= 1e-9, f"C loop and kernel differ by {diff.max():.3g}"
    times = {"numba": [], "C": []}
    for r in range(rounds):  # alternate, so that both see the same machine
        for name, fn in (("numba", solve_small_angle), ("C", c_loop))[:: 1 if r % 2 == 0 else -1]:
            t0 = time.perf_counter()
            fn(*args, *outs[0])
            times[name].append(time.perf_counter() - t0)
    nb_rate, c_rate = (n / statistics.median(times[k]) for k in ("numba", "C"))
    pairs = statistics.median(c / t for c, t in zip(times["C"], times["numba"]))
    print(f"small_angle kernel      : {nb_rate / 1e6:6.2f} M poses/s  "
          f"(numba, one thread, median of {rounds} runs of {n:,})")
    print(f"  baseline plain C loop : {c_rate / 1e6:6.2f} M poses/s  (cc -O2, same arrays, outputs equal to 1e-9)"
          f"  -> kernel at {nb_rate / c_rate:.2f}x the C loop (per-run pairs {pairs:.2f}x; target >= 1.0x)")


def bench_classification(terrain, size, rng):
    from scipy.spatial import cKDTree

    x, y, h = drive(100_000, size)
    n_samples, n_hazards = x.size, 10_000
    hx, hy = rng.uniform(0, size, n_hazards), rng.uniform(0, size, n_hazards)
    hr = rng.uniform(0.2, 3.0, n_hazards)
    hazards = [wits.Hazard(x=a, y=b, radius=c) for a, b, c in zip(hx, hy, hr)]  # z from the terrain
    footprint = wits.rovers.get("m2020").footprint()

    def indexed():
        zones = FilledHazards(hazards, terrain)
        index = HazardIndex(zones.x, zones.y, zones.radius)
        margin, _ = index.margins(x, y, h, footprint)
        return classify(margin, 1.0, 0.3)

    def plain_tree():
        return cKDTree(np.column_stack([hx, hy])).query(np.column_stack([x, y]), k=1)

    indexed()  # numba's cache loaded once, outside the timing
    med, _ = timed(indexed, 7)
    t_tree, _ = timed(plain_tree, 7)
    sub = slice(0, n_samples // 100)

    def brute():
        fx0, fx1, fy = footprint
        rad = np.radians(h[sub])[:, None]
        dx, dy = hx[None, :] - x[sub, None], hy[None, :] - y[sub, None]
        fwd = dx * np.sin(rad) + dy * np.cos(rad)
        left = -dx * np.cos(rad) + dy * np.sin(rad)
        qx = np.maximum(np.abs(fwd - (fx0 + fx1) / 2) - (fx1 - fx0) / 2, 0)
        qy = np.maximum(np.abs(left) - fy, 0)
        return classify((np.hypot(qx, qy) - hr).min(axis=1), 1.0, 0.3)

    t_brute, _ = timed(brute, 1)
    assert (brute() == indexed()[sub]).all(), "index and brute force disagree"
    print(f"classify {n_samples:,} samples x {n_hazards:,} hazards: {med * 1e3:.1f} ms  (median of 7; heights, index, "
          f"margins, classes)")
    print(f"  baseline cKDTree      : {t_tree * 1e3:.1f} ms  (build + query(k=1), median of 7)"
          f"  -> {med / t_tree:.2f}x of it (target <= 2x)")
    print(f"  baseline brute force  : {t_brute * 100:.3f} s  (all pairs, timed on {n_samples // 100:,} samples x 100)"
          f"  -> index is {t_brute * 100 / med:.0f}x faster")


def main():
    size = 204.8
    t0 = time.perf_counter()
    terrain = wits.Terrain.synthetic(seed=7, size_m=size, cell_size=0.1)
    print(f"terrain: synthetic 2048 x 2048, 0.1 m cells, built in {time.perf_counter() - t0:.2f} s")
    bench_poses(terrain, wits.rovers.get("m2020"), size)
    bench_classification(terrain, size, np.random.default_rng(1))


if __name__ == "__main__":
    main()
