"""The simulated rover's benchmark: `make bench`. Speed, memory and its agreement with the pose solver.

- Speed: a 100 m straight drive of m2020 at its nominal speed (``drive_speed_mps``, 0.042 m/s: 2381 s
  of rover time) with telemetry at 10 Hz, on the Gale DEM of the test data (1 m cells) and on the
  mission-scale DEM (8192 × 16384 cells, read from ``$WITS_BENCH_DATA``, never generated here),
  each as × real time (simulated seconds per wall second) and peak memory (each case in a process of
  its own: its peak RSS). Baselines from the same run: the same drive on a flat field of the same
  cells, and the exact pose solver's poses per second at the drive's 10 Hz rows. Beside it, a 90°
  turn in place at the preset's rate where the drive ended.
- Settle agreement: the rover dropped at 200 random poses on the Gale DEM (valid, within the tilt
  limit) against ``wits.solve_poses(mode="exact")`` at the same x, y, heading: median and p95 of
  |difference| in pitch, roll, rocker, bogie, and the contact-model terms behind them.
"""
from __future__ import annotations

import json
import math
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import wits
from wits.physics import RoverModel, drive, settle
from wits.physics.state import wheel_centres

ROOT = Path(__file__).resolve().parents[1]
GALE = ROOT / "tests" / "data" / "gale" / "gale_dem_1m.tif"
MISSION = Path(os.environ.get("WITS_BENCH_DATA") or Path.home() / ".cache" / "wits" / "bench-mission")
DRIVE_M = 100.0
N_SETTLE = 200


def speed_of(rover) -> float:
    return float(getattr(rover, "drive_speed_mps", None) or 0.042)


def straight_route(terrain, rover, length: float, seed: int):
    """A start (x, y, heading) whose ``length`` m straight ahead has a valid exact pose every 0.5 m."""
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = terrain.bounds
    for _ in range(2000):
        h = rng.uniform(0, 360)
        dx, dy = math.sin(math.radians(h)), math.cos(math.radians(h))
        x, y = rng.uniform(x0 + 8, x1 - 8), rng.uniform(y0 + 8, y1 - 8)
        ex, ey = x + length * dx, y + length * dy
        if not (x0 + 8 < ex < x1 - 8 and y0 + 8 < ey < y1 - 8):
            continue
        s = np.arange(0.0, length + 0.5, 0.5)
        p = wits.solve_poses(terrain, rover, x + s * dx, y + s * dy, h, mode="exact")
        if not (p.flags & 0x7F).any():
            return x, y, h
    raise SystemExit("no valid straight route found")


def case(name: str) -> dict:
    """One speed case, run in this process (a child of main): its figures as a dict."""
    rover = wits.rovers.get("m2020")
    if name == "mission":
        terrain = wits.Terrain.open(MISSION / "dem.tif")
        # The route is looked for in a 300 m box mid-DEM; the model crops the whole DEM around it itself.
        x, y, h = straight_route(terrain.crop_around(*_mission_box(terrain), align=1), rover, DRIVE_M, seed=3)
    else:
        terrain = wits.Terrain.open(GALE)
        x, y, h = straight_route(terrain, rover, DRIVE_M, seed=1)
        if name == "flat":  # the same cells, every height 0
            terrain = wits.Terrain.from_array(np.zeros(terrain.shape), terrain.resolution, terrain.origin)
    dx, dy = math.sin(math.radians(h)), math.cos(math.radians(h))
    ex, ey = x + DRIVE_M * dx, y + DRIVE_M * dy
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    t0 = time.perf_counter()
    model = RoverModel(terrain, rover, around=(min(x, ex), min(y, ey), max(x, ex), max(y, ey)))
    build_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    cols = drive(model, (x, y, h), [{"kind": "drive", "distance_m": DRIVE_M, "speed_mps": speed_of(rover)}])
    wall = time.perf_counter() - t0
    travelled = math.hypot(cols["x"][-1] - cols["x"][0], cols["y"][-1] - cols["y"][0])
    out = {"case": name, "sim_s": float(cols["t_s"][-1]), "wall_s": wall, "build_s": build_s,
           "rows": int(cols["t_s"].size), "travelled_m": travelled, "field": list(model.shape),
           "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, "rss_before_mb": rss_before}
    # A turn in place of 90° at the preset's rate where the drive ended (its steered corner wheels
    # and scrubbing middle ones cost the solver more iterations per step than rolling straight).
    rate = float(getattr(rover, "turn_rate_deg_s", None) or 1.382)
    t0 = time.perf_counter()
    turn = drive(model, (float(cols["x"][-1]), float(cols["y"][-1]), float(cols["heading_deg"][-1])),
                 [{"kind": "turn", "angle_deg": 90.0, "rate_deg_s": rate}])
    out["turn_x_rt"] = float(turn["t_s"][-1]) / (time.perf_counter() - t0)
    # Baseline: the exact solver at the drive's own rows.
    wits.solve_poses(terrain, rover, cols["x"][:10], cols["y"][:10], cols["heading_deg"][:10], mode="exact")
    t0 = time.perf_counter()
    wits.solve_poses(terrain, rover, cols["x"], cols["y"], cols["heading_deg"], mode="exact")
    out["exact_poses_per_s"] = cols["x"].size / (time.perf_counter() - t0)
    return out


def _mission_box(terrain):
    """A 300 m box in the middle of the mission DEM (the crop the drive needs, not the whole DEM)."""
    x0, y0, x1, y1 = terrain.bounds
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    return cx - 150, cy - 150, cx + 150, cy + 150


def settle_table(n: int = N_SETTLE, seed: int = 1, tyre_width: float | None = None) -> dict:
    """Settled poses against the exact solver at ``n`` random valid poses on the Gale DEM.

    ``tyre_width`` replaces the wheels' width in the compiled model (an attribution experiment: a thin
    disc touches the ground in its own plane, as the exact solver's wheel does across the track).
    """
    terrain = wits.Terrain.open(GALE)
    rover = wits.rovers.get("m2020")
    model = RoverModel(terrain, rover)
    if tyre_width is not None:
        for i in range(model.model.ngeom):
            if model.model.geom(i).name.startswith("tyre_"):
                model.model.geom_size[i][1] = tyre_width / 2
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = terrain.bounds
    xs, ys, hs = rng.uniform(x0 + 5, x1 - 5, 4 * n), rng.uniform(y0 + 5, y1 - 5, 4 * n), rng.uniform(0, 360, 4 * n)
    exact = wits.solve_poses(terrain, rover, xs, ys, hs, mode="exact")
    keep = np.flatnonzero(((exact.flags & 3) == 0) & (exact.tilt_deg <= rover.limits.tilt_deg))[:n]
    keys = ("pitch_deg", "roll_deg", "rocker_left_deg", "bogie_left_deg", "bogie_right_deg")
    diff = {k: [] for k in keys}
    contact, tri, moved, rest, landed = [], [], [], 0, []
    t0 = time.perf_counter()
    for i in keep:
        s = settle(model, xs[i], ys[i], hs[i])
        rest += bool(s["at_rest"])
        moved.append(math.hypot(s["x"] - xs[i], s["y"] - ys[i]))
        landed.append((s["x"], s["y"], s["heading_deg"], *(s[k] for k in keys)))
        for k in keys:
            diff[k].append(s[k] - float(getattr(exact, k)[i]))
        # The contact model's terms at the settled wheels: the axle's height above the bilinear terrain
        # straight under it, minus the radius (0 in the exact solver's model), and MuJoCo's triangulated
        # field against the bilinear surface at the same points.
        c = wheel_centres(model)
        bil = terrain.height(c[:, 0], c[:, 1])
        contact.extend(c[:, 2] - bil - rover.wheel_radius)
        tri.extend(model.field_height(c[:, 0], c[:, 1]) - bil)
    wall = time.perf_counter() - t0
    # The same against the exact solver where the rover landed (it moves by millimetres as it lands).
    land = np.array(landed)
    again = wits.solve_poses(terrain, rover, land[:, 0], land[:, 1], land[:, 2], mode="exact")
    at_landing = {k: np.abs(land[:, 3 + j] - getattr(again, k)) for j, k in enumerate(keys)}
    at_landing["bogie_deg"] = np.concatenate([at_landing["bogie_left_deg"], at_landing["bogie_right_deg"]])
    stats = {k: (float(np.median(np.abs(v))), float(np.percentile(np.abs(v), 95))) for k, v in diff.items()}
    stats["bogie_deg"] = tuple(float(f(np.abs(diff["bogie_left_deg"] + diff["bogie_right_deg"]), *a))
                               for f, a in ((np.median, ()), (np.percentile, (95,))))
    landing = {k: (float(np.median(v)), float(np.percentile(v, 95))) for k, v in at_landing.items()}
    return {"n": int(keep.size), "wall_s": wall, "at_rest": rest, "stats": stats, "landing": landing,
            "moved_m": (float(np.median(moved)), float(np.percentile(moved, 95))),
            "contact_m": (float(np.median(np.abs(contact))), float(np.percentile(np.abs(contact), 95))),
            "tri_m": (float(np.median(np.abs(tri))), float(np.percentile(np.abs(tri), 95)))}


def run_child(name: str) -> dict | None:
    proc = subprocess.run([sys.executable, __file__, "--case", name], capture_output=True, text=True)
    if proc.returncode != 0:
        print(f"  {name}: failed\n{proc.stderr[-2000:]}")
        return None
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    print(f"wits.physics: m2020, a {DRIVE_M:.0f} m straight drive at {speed_of(wits.rovers.get('m2020'))} m/s, "
          "telemetry at 10 Hz (each case in its own process)")
    results = {name: run_child(name) for name in ("flat", "gale")}
    if (MISSION / "done").exists():
        results["mission"] = run_child("mission")
    else:
        print(f"  mission-scale DEM not found in {MISSION} (benchmarks/mission_data.py makes it): skipped")
    for name, r in results.items():
        if r is None:
            continue
        print(f"  {name:8s}: {r['sim_s'] / r['wall_s']:6.1f}x real time ({r['sim_s']:.0f} s simulated in "
              f"{r['wall_s']:.1f} s; field {r['field'][0]}x{r['field'][1]} cells, built in {r['build_s']:.2f} s), "
              f"peak RSS {r['peak_rss_mb']:.0f} MB ({r['rss_before_mb']:.0f} MB before the model), travelled {r['travelled_m']:.2f} m; "
              f"baseline: exact solver {r['exact_poses_per_s']:,.0f} poses/s at the same {r['rows']} rows; "
              f"a 90° turn in place at the end: {r['turn_x_rt']:.1f}x real time")
    t = settle_table()
    print(f"settle agreement, {t['n']} random poses on the Gale DEM against solve_poses(mode='exact') "
          f"({t['wall_s']:.1f} s, {t['at_rest']} came to rest within 8 s, moved median {t['moved_m'][0] * 1000:.0f} mm, "
          f"p95 {t['moved_m'][1] * 1000:.0f} mm while landing):")
    print("  |difference|      median     p95    target p95   (exact where it landed: median, p95)")
    targets = {"pitch_deg": 1.0, "roll_deg": 1.0, "rocker_left_deg": 2.0, "bogie_deg": 2.0}
    for k, target in targets.items():
        med, p95 = t["stats"][k]
        lmed, lp95 = t["landing"][k]
        print(f"  {k:16s} {med:7.3f}° {p95:7.3f}°   {target:.0f}° {'ok' if p95 <= target else 'MISSED':6s}  "
              f"({lmed:.3f}°, {lp95:.3f}°)")
    disc = settle_table(tyre_width=0.02)
    print("  attribution, the same poses with the tyres made 2 cm wide discs (p95): " + ", ".join(
        f"{k.removesuffix('_deg').removesuffix('_left')} {disc['stats'][k][1]:.3f}° (was {t['stats'][k][1]:.3f}°)"
        for k in targets) + f"; contact term p95 {disc['contact_m'][1] * 1000:.1f} mm (was {t['contact_m'][1] * 1000:.1f})")
    print(f"  contact model: axle height above the bilinear terrain under it minus the radius (0 in the exact "
          f"solver) median {t['contact_m'][0] * 1000:.1f} mm, p95 {t['contact_m'][1] * 1000:.1f} mm; MuJoCo's "
          f"triangulated field against the bilinear surface at the wheels median {t['tri_m'][0] * 1000:.1f} mm, "
          f"p95 {t['tri_m'][1] * 1000:.1f} mm")


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--case":
        print(json.dumps(case(sys.argv[2])))
    else:
        main()
