"""Slip, calibrated on the simulated rover (issue 25 §6 and its fidelity section): a slip model fitted on
five MuJoCo drives uphill predicts five held-out drives on other slopes at least twice as well as the
prediction without slip."""
import math

import numpy as np

import wits
from wits.physics import RoverModel, drive
from wits.slip import NO_SLIP, commanded_speed, fit_slip, measured_slip, predict_waypoints, slope_along

M2020 = wits.rovers.get("m2020")
LENGTH_M, SPEED = 3.0, 0.1  # above m2020's 0.042 m/s so that each drive takes a second (slip hardly depends on it)
START = (10.0, 4.0)


def plane(deg: float, n: int = 40, cell: float = 0.5):
    """A plane rising to the north at ``deg`` degrees."""
    c = (np.arange(n) + 0.5) * cell
    return wits.Terrain.from_array(np.tile((math.tan(math.radians(deg)) * c[::-1])[:, None], (1, n)), cell_size=cell)


def uphill_drive(deg: float):
    terrain = plane(deg)
    cols = drive(RoverModel(terrain, M2020), (*START, 0.0), [{"kind": "drive", "distance_m": LENGTH_M, "speed_mps": SPEED}])
    return terrain, cols


def planned_samples(terrain):
    """The plan's samples as the prediction takes them: s, x, y, heading and the slope along it."""
    s = np.linspace(0.0, LENGTH_M, 61)
    x, y, h = np.full_like(s, START[0]), START[1] + s, np.zeros_like(s)
    wheelbase = float(np.ptp(M2020.wheel_positions()[:, 0]))
    return {"s": s, "x": x, "y": y, "heading_deg": h, "pitch_deg": slope_along(terrain, x, y, h, wheelbase)}


def final_error(cols, predicted) -> float:
    return math.hypot(cols["x"][-1] - predicted["x"], cols["y"][-1] - predicted["y"])


def test_a_slip_model_fitted_on_five_drives_halves_the_error_of_five_others():
    wheelbase = float(np.ptp(M2020.wheel_positions()[:, 0]))
    slopes, slips = [], []
    for deg in (4.0, 8.0, 12.0, 16.0, 20.0):
        terrain, cols = uphill_drive(deg)
        speed = commanded_speed(cols, M2020.wheel_radius)
        slips.append(measured_slip(cols["t_s"], cols["x"], cols["y"], cols["heading_deg"], speed))
        slopes.append(slope_along(terrain, cols["x"], cols["y"], cols["heading_deg"], wheelbase))
    model = fit_slip(np.concatenate(slopes), np.concatenate(slips))
    assert model.slip(20.0) > model.slip(4.0) > -0.01  # it slips more the steeper it climbs
    without, with_model = [], []
    for deg in (6.0, 10.0, 14.0, 18.0, 22.0):
        terrain, cols = uphill_drive(deg)
        samples = planned_samples(terrain)
        without.append(final_error(cols, predict_waypoints([0.0, LENGTH_M], samples, NO_SLIP)[-1]["predicted"]))
        with_model.append(final_error(cols, predict_waypoints([0.0, LENGTH_M], samples, model)[-1]["predicted"]))
    assert np.mean(with_model) <= 0.5 * np.mean(without), (with_model, without)
    assert without[-1] > without[0]  # the plain prediction's error grows with the slope
