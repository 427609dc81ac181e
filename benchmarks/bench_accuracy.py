"""Accuracy of the small-angle solver against the exact one, by tilt band (docs/engine.md), and their speeds.

200,000 random poses (position and heading) on a 200 m synthetic Mars terrain at 0.1 m, solved by both
solvers; for each band of the exact pose's tilt, the median, 99th percentile and largest absolute
difference of pitch, roll and the rocker and bogie angles (degrees), over poses both solved without
flags. The exact solver is the reference: it solves the linkage's closure equations
(tests/test_exact_reference.py checks it against an independent solution).
"""
from __future__ import annotations

import time

import numpy as np

import wits

BANDS = [(0, 5), (5, 10), (10, 15), (15, 20), (20, 30)]
ANGLES = ["pitch_deg", "roll_deg", "rocker_left_deg", "rocker_right_deg", "bogie_left_deg", "bogie_right_deg"]


def main() -> None:
    terrain = wits.Terrain.synthetic(seed=4, size_m=200, cell_size=0.1)
    rover = wits.rovers.get("m2020")
    rng = np.random.default_rng(1)
    n = 200_000
    x, y = rng.uniform(10, 190, n), rng.uniform(10, 190, n)
    heading = rng.uniform(0, 360, n)
    timed = {}
    poses = {}
    for mode in ("small_angle", "exact"):
        wits.solve_poses(terrain, rover, x[:100], y[:100], heading[:100], mode=mode)  # compiled
        t = time.perf_counter()
        poses[mode] = wits.solve_poses(terrain, rover, x, y, heading, mode=mode)
        timed[mode] = time.perf_counter() - t
    small, exact = poses["small_angle"], poses["exact"]
    ok = (small.flags == 0) & (exact.flags == 0)
    tilt = exact.tilt_deg
    print(f"accuracy: {n:,} random poses on a 200 m synthetic terrain, {int(ok.sum()):,} solved by both without "
          f"flags; small_angle {n / timed['small_angle'] / 1e6:.2f} M poses/s, exact {n / timed['exact'] / 1e6:.2f} "
          f"M poses/s ({timed['exact'] / timed['small_angle']:.1f}x the time)")
    print(f"{'tilt band':<10} {'poses':>8}  " + "  ".join(f"{a[:-4]:>22}" for a in ANGLES))
    print(f"{'':<10} {'':>8}  " + "  ".join(f"{'median / p99 / max':>22}" for _ in ANGLES))
    for lo, hi in BANDS:
        inside = ok & (tilt >= lo) & (tilt < hi)
        cells = []
        for a in ANGLES:
            d = np.abs(getattr(small, a)[inside] - getattr(exact, a)[inside])
            cells.append("—" if d.size == 0 else f"{np.median(d):.2f} / {np.percentile(d, 99):.2f} / {d.max():.2f}")
        print(f"{f'{lo}-{hi}°':<10} {int(inside.sum()):>8}  " + "  ".join(f"{c:>22}" for c in cells))


if __name__ == "__main__":
    main()
