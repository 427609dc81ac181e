"""The telescience loop on the Gale DEM (issue 25): drives planned, driven by the MuJoCo rover, compared
and calibrated.

- The residual table of a drive: a planned 8 m route of two legs (a turn in place between), its
  command sequence driven by the simulated m2020 at its speed, compared with the plan
  (wits.residuals): RMS and maximum of each residual, the final position error.
- The slip model's held-out improvement: ten 6 m drives on random straight routes; a model fitted on
  five predicts the final position of the other five; the final error with it beside the prediction
  without slip (the baseline, same drives, same run).

Run: ``python benchmarks/bench_loop.py`` (part of ``make bench``).
"""
from __future__ import annotations

import math
import time

import numpy as np

import wits
from bench_physics import GALE, straight_route
from wits.commands import sequence_for
from wits.physics import RoverModel, drive
from wits.residuals import RESIDUALS, Schedule, compare
from wits.slip import NO_SLIP, commanded_speed, fit_slip, measured_slip, odometry, predict_waypoints, slope_along

ROVER = wits.rovers.get("m2020")
WHEELBASE = float(np.ptp(ROVER.wheel_positions()[:, 0]))
UNITS = {"along_m": "m", "cross_m": "m"}


def driven(terrain, waypoints, start_heading):
    """(samples, sequence, telemetry) of a route driven by the simulated rover."""
    seq = sequence_for(terrain, ROVER, waypoints, start_heading_deg=start_heading, step=0.05, mode="exact")
    result = wits.simulate(terrain, ROVER, waypoints, step=0.05, mode="exact", start_heading_deg=start_heading)
    xs, ys = zip(*waypoints)
    box = (min(xs) - 5, min(ys) - 5, max(xs) + 5, max(ys) + 5)
    cols = drive(RoverModel(terrain, ROVER, around=box), (seq.start.x, seq.start.y, seq.start.heading_deg),
                 seq.primitives())
    return result.samples, seq, cols


def residual_table(terrain) -> None:
    x, y, h = straight_route(terrain, ROVER, 4.0, seed=11)
    a = (x + 4 * math.sin(math.radians(h)), y + 4 * math.cos(math.radians(h)))
    b = (a[0] + 4 * math.sin(math.radians(h + 30)), a[1] + 4 * math.cos(math.radians(h + 30)))
    t0 = time.perf_counter()
    samples, seq, cols = driven(terrain, [(x, y), a, b], h)
    wall = time.perf_counter() - t0
    t0 = time.perf_counter()
    res = compare(cols, samples, Schedule.from_commands([c.model_dump() for c in seq.commands]),
                  progress=odometry(cols, ROVER.wheel_radius))
    compare_s = time.perf_counter() - t0
    print(f"residuals of a drive on the Gale DEM: 4 m, a +30 deg turn, 4 m ({seq.totals.duration_s:.0f} s of "
          f"rover time driven in {wall:.1f} s; compared in {compare_s * 1000:.1f} ms)")
    print(f"  {'residual':<18} {'rms':>9} {'max':>9}  samples")
    for name in RESIDUALS:
        st = res.summary[name]
        if st["samples"]:
            unit = UNITS.get(name, "deg")
            print(f"  {name:<18} {st['rms']:>7.3f} {unit:<2}{st['max_abs']:>7.3f} {unit:<2} {st['samples']}")
    f = res.final
    print(f"  final position error {f['position_error_m']:.3f} m (along {f['along_m']:+.3f} m, cross "
          f"{f['cross_m']:+.3f} m, heading {f['heading_deg']:+.2f} deg)")


def _fit_and_predict(training, heldout_drives, terrain_of):
    """(model, final errors without slip, with it): fitted on ``training``, predicting ``heldout_drives``
    (each ``(samples, telemetry, key)``; ``terrain_of(key)`` its terrain)."""
    slopes, slips = [], []
    for _samples, cols, key in training:
        speed = commanded_speed(cols, ROVER.wheel_radius)
        slips.append(measured_slip(cols["t_s"], cols["x"], cols["y"], cols["heading_deg"], speed))
        slopes.append(slope_along(terrain_of(key), cols["x"], cols["y"], cols["heading_deg"], WHEELBASE))
    model = fit_slip(np.concatenate(slopes), np.concatenate(slips))
    without, with_model = [], []
    for samples, cols, key in heldout_drives:
        slope = slope_along(terrain_of(key), samples["x"], samples["y"], samples["heading_deg"], WHEELBASE)
        plan = {**samples, "pitch_deg": slope}
        for m, out in ((NO_SLIP, without), (model, with_model)):
            p = predict_waypoints([0.0, float(samples["s"][-1])], plan, m)[-1]["predicted"]
            out.append(math.hypot(cols["x"][-1] - p["x"], cols["y"][-1] - p["y"]))
    return model, without, with_model


def _report(title, model, without, with_model):
    ratio = np.mean(with_model) / max(np.mean(without), 1e-9)
    print(f"{title} (slip(-10)={model.slip(-10.0):+.4f}, slip(0)={model.slip(0.0):+.4f}, "
          f"slip(10)={model.slip(10.0):+.4f}, slip(20)={model.slip(20.0):+.4f}):")
    print(f"  final position error without slip (baseline) mean {np.mean(without) * 100:5.1f} cm, "
          f"median {np.median(without) * 100:5.1f} cm")
    print(f"  with the slip model                  mean {np.mean(with_model) * 100:5.1f} cm, "
          f"median {np.median(with_model) * 100:5.1f} cm   mean ratio {ratio:.2f}")


def heldout(terrain, n: int = 10) -> None:
    """Random straight 6 m routes on the Gale DEM (any heading): five fitted, five predicted."""
    drives = []
    for i in range(n):
        x, y, h = straight_route(terrain, ROVER, 6.0, seed=100 + i)
        end = (x + 6 * math.sin(math.radians(h)), y + 6 * math.cos(math.radians(h)))
        samples, _seq, cols = driven(terrain, [(x, y), end], h)
        drives.append((samples, cols, None))
    _report(f"slip model held out on the Gale DEM: {n // 2} random 6 m drives fitted, {n - n // 2} predicted",
            *_fit_and_predict(drives[: n // 2], drives[n // 2:], lambda _k: terrain))


def heldout_planes() -> None:
    """Uphill 4 m drives on planes: fitted at 4, 8, 12, 16, 20 deg, predicted at 6, 10, 14, 18, 22."""
    planes, drives = {}, {}
    for deg in (4, 8, 12, 16, 20, 6, 10, 14, 18, 22):
        c = (np.arange(60) + 0.5) * 0.5
        planes[deg] = wits.Terrain.from_array(np.tile((math.tan(math.radians(deg)) * c[::-1])[:, None], (1, 60)), 0.5)
        samples, _seq, cols = driven(planes[deg], [(15.0, 5.0), (15.0, 9.0)], 0.0)
        drives[deg] = (samples, cols, deg)
    _report("slip model held out on planes uphill: 5 slopes fitted, 5 others predicted",
            *_fit_and_predict([drives[d] for d in (4, 8, 12, 16, 20)], [drives[d] for d in (6, 10, 14, 18, 22)],
                              planes.get))


def main() -> None:
    terrain = wits.Terrain.open(GALE)
    residual_table(terrain)
    heldout(terrain)
    heldout_planes()


if __name__ == "__main__":
    main()
