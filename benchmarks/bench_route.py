"""Route-repair benchmark: `make bench`. A 200 m route across 30 boulders, repaired to an all-safe path.

- wits.repair_route on a 250 m synthetic terrain (0.1 m cells, m2020, plan defaults: step 0.05 m,
  safe 1.0 m, collision 0.3 m, small_angle), the straight route crossing a field of 30 hazards;
  against the baseline of one wits.simulate of the straight route in the same run, so the ratio
  says how many simulations' worth of time a repair costs.
- the "no path" answer for the same route with the goal walled in by a ring of boulders.
Medians of 5 runs after a warm-up (JIT compilation and the terrain's cached filters); the
machine is shared and noisy, so the ratio matters more than the absolute time.
"""
from __future__ import annotations

import math
import statistics
import time

import numpy as np

import wits

START, GOAL = (25.0, 40.0), (185.0, 160.0)  # 200 m apart


def timed(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times, out


def boulder_field(n=30, seed=7):
    """Boulders strewn along the straight route, up to ~8 m either side, one right on it."""
    rng = np.random.default_rng(seed)
    d = np.subtract(GOAL, START)
    normal = np.array([-d[1], d[0]]) / np.hypot(*d)
    out = [wits.Hazard(x=START[0] + 0.5 * d[0], y=START[1] + 0.5 * d[1], radius=1.2, comment="on the line")]
    for f, off, r in zip(rng.uniform(0.1, 0.9, n - 1), rng.normal(0.0, 4.0, n - 1), rng.uniform(0.6, 1.5, n - 1)):
        c = np.add(START, f * d) + off * normal
        out.append(wits.Hazard(x=float(c[0]), y=float(c[1]), radius=float(r)))
    return out


def main() -> None:
    terrain = wits.Terrain.synthetic(seed=7, size_m=250.0, cell_size=0.1)
    rover = wits.rovers.get("m2020")
    hazards = boulder_field()
    route = [START, GOAL]
    wits.simulate(terrain, rover, route, hazards)  # warm-up: compile, filter the terrain once
    wits.repair_route(terrain, rover, route, hazards)
    base, _, straight = timed(lambda: wits.simulate(terrain, rover, route, hazards), 5)
    med, runs, fix = timed(lambda: wits.repair_route(terrain, rover, route, hazards), 5)
    assert fix.ok, fix.message
    check = wits.simulate(terrain, rover, fix.waypoints, hazards)
    green = bool((check.samples.hazard_class == "safe").all()) and check.summary["violations"] == 0
    s = straight.summary
    print(f"repair_route 200 m      : {med:6.2f} s  (median of 5; runs {min(runs):.2f}-{max(runs):.2f} s; "
          f"{len(hazards)} hazards; straight route {s['risky_m'] + s['collision_m']:.1f} m risky/collision, "
          f"{s['violations']} flagged samples)")
    print(f"  proposal              : {len(fix.waypoints)} waypoints, {fix.length_m:.1f} m "
          f"({fix.length_m / math.dist(START, GOAL):.3f}x the straight 200 m), independent simulate all safe: {green}")
    print(f"  baseline simulate     : {base * 1e3:6.1f} ms  (one wits.simulate of the straight route, "
          f"{s['samples']:,} samples) -> a repair costs {med / base:,.0f} simulations")
    ring = [wits.Hazard(x=GOAL[0] + 7 * math.cos(a), y=GOAL[1] + 7 * math.sin(a), radius=1.0, comment="ring")
            for a in np.linspace(0, 2 * math.pi, 24, endpoint=False)]
    walled = hazards + ring
    med_no, _, blocked = timed(lambda: wits.repair_route(terrain, rover, route, walled), 5)
    assert not blocked.ok
    print(f"repair_route no path    : {med_no:6.2f} s  (goal walled in by 24 boulders; median of 5; "
          f"blocked {math.dist(blocked.blocked_at, GOAL):.1f} m from the goal)")


if __name__ == "__main__":
    main()
