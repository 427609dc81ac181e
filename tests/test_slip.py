"""The slip model (wits.slip): measured slip of tracks built with a known slip, the fit, the predictions."""
import numpy as np
import pytest

from wits.errors import InputError
from wits.slip import (DEFAULT_GROWTH, K95, NO_SLIP, SlipModel, binned, commanded_speed, fit_slip,
                       growth_from_residuals, measured_slip, predict_waypoints, slope_along)
from wits.terrain import Terrain


def test_the_fit_recovers_a_known_slip_curve_through_noise_and_keeps_the_sides_apart():
    rng = np.random.default_rng(7)
    theta = rng.uniform(-12, 22, 3000)
    truth = SlipModel(a=0.03, b=0.004, c=0.0007, d=0.006)
    fitted = fit_slip(theta, truth.slip(theta) + rng.normal(0, 0.02, theta.size))
    grid = np.linspace(-12, 22, 35)
    assert np.max(np.abs(fitted.slip(grid) - truth.slip(grid))) < 0.01
    assert fitted.sigma == pytest.approx(0.02, rel=0.1) and fitted.samples == 3000
    assert fitted.slope_min_deg < -11.9 and fitted.slope_max_deg > 21.9
    # only uphill measurements: nothing is said about downhill
    uphill = fit_slip(theta[theta > 1], truth.slip(theta[theta > 1]))
    assert uphill.d == uphill.e == 0.0 and uphill.c == pytest.approx(0.0007, rel=1e-6)


def test_too_few_measurements_are_refused_by_name():
    with pytest.raises(InputError) as err:
        fit_slip(np.arange(5.0), np.zeros(5))
    assert err.value.field == "drives"


def test_slip_is_measured_where_the_rover_drives_straight_and_nowhere_else():
    dt, speed = 0.1, 0.042
    t = np.arange(0, 300.0, dt)
    true_slip = np.where(t < 100, 0.0, np.where(t < 200, 0.25, -0.1))
    commanded = np.where((t >= 140) & (t < 150), 0.0, speed)  # a stop of 10 s in the middle
    y = np.r_[0.0, np.cumsum((commanded * (1 - true_slip))[:-1] * dt)]
    heading = np.where(t < 250, 0.0, 0.0)
    slip = measured_slip(t, np.zeros_like(t), y, heading, commanded, window_s=2.0)
    steady = (np.abs(t - 50) < 40) | (np.abs(t - 120) < 15) | (np.abs(t - 225) < 20)
    np.testing.assert_allclose(slip[steady], true_slip[steady], atol=1e-9)
    assert np.isnan(slip[(t > 139.5) & (t < 150.5)]).all()  # windows touching the stop
    assert np.isnan(slip[:10]).all() and np.isnan(slip[-10:]).all()  # windows off either end


def test_a_turn_in_place_is_not_slip():
    t = np.arange(0, 20.0, 0.1)
    heading = np.where(t < 10, 0.0, (t - 10) * 9.0)  # 9 deg/s from t = 10
    y = np.minimum(t, 10.0) * 0.042
    slip = measured_slip(t, np.zeros_like(t), y, heading, 0.042)
    assert np.isnan(slip[t > 10.2]).all() and np.isfinite(slip[(t > 1.5) & (t < 8.5)]).all()


def test_the_commanded_speed_is_the_mean_wheel_rate_times_the_radius():
    rates = {"wheel_rate_left_front_deg_s": [10.0, 20.0], "wheel_rate_left_middle_deg_s": [10.0, 20.0],
             "wheel_rate_left_rear_deg_s": [10.0, 20.0], "wheel_rate_right_front_deg_s": [10.0, -20.0],
             "wheel_rate_right_middle_deg_s": [10.0, -20.0], "wheel_rate_right_rear_deg_s": [10.0, -20.0]}
    np.testing.assert_allclose(commanded_speed(rates, 0.25), [np.radians(10) * 0.25, 0.0], atol=1e-12)
    assert commanded_speed({"t_s": [0.0]}, 0.25) is None


@pytest.mark.parametrize("heading,expected", [(0.0, np.degrees(np.arctan(0.1))), (180.0, -np.degrees(np.arctan(0.1))), (90.0, 0.0), (270.0, 0.0),
                                              (45.0, np.degrees(np.arctan(0.1 * np.cos(np.radians(45)))))])
def test_the_slope_along_the_heading_has_the_sign_of_climbing(heading, expected):
    rows = np.arange(200.0)[::-1, None]  # row 0 is north: the plane rises 10 % to the north
    plane = Terrain.from_array(np.tile(rows * 0.1 * 0.1, (1, 200)), 0.1)
    assert float(slope_along(plane, 10.0, 10.0, heading, 2.0)) == pytest.approx(expected, abs=1e-4)  # float32 heights


def _l_plan(pitch_first_leg):
    s = np.arange(0.0, 20.0001, 0.05)
    return {"s": s, "x": np.where(s <= 10, 0.0, s - 10), "y": np.minimum(s, 10.0),
            "heading_deg": np.where(s < 10, 0.0, 90.0), "pitch_deg": np.where(s < 10, pitch_first_leg, 0.0)}


def test_the_shortfall_of_an_uphill_leg_moves_every_later_waypoint():
    model = SlipModel(b=0.02)  # slip 0.2 at 10 deg uphill, none on the flat
    # (the samples are 5 cm apart: the leg's last interval rises from flat, hence the 1 cm tolerance)
    out = predict_waypoints([0.0, 10.0, 20.0], _l_plan(10.0), model)
    assert out[1]["shortfall_m"] == pytest.approx(2.0, abs=0.01) and out[1]["slip"] == pytest.approx(0.2, abs=1e-3)
    assert out[1]["predicted"]["y"] == pytest.approx(8.0, abs=0.01)
    # the second leg turns east 2 m early and drives its full 10 m on the flat
    assert out[2]["predicted"] == pytest.approx({"x": 10.0, "y": 8.0}, abs=0.01)
    assert out[2]["planned"] == {"x": 10.0, "y": 10.0} and out[2]["shortfall_m"] == pytest.approx(2.0, abs=0.01)
    assert predict_waypoints([0.0, 10.0, 20.0], _l_plan(10.0), NO_SLIP)[2]["predicted"] == pytest.approx({"x": 10.0, "y": 10.0})


def test_the_ellipse_grows_with_the_distance_driven_and_faces_along_the_track():
    qa, qc = 0.04, 0.01
    out = predict_waypoints([0.0, 10.0, 20.0], _l_plan(0.0), NO_SLIP, growth=(qa, qc))
    assert out[0]["ellipse"]["semi_major_m"] == 0.0
    first = out[1]["ellipse"]
    assert first["semi_major_m"] == pytest.approx(K95 * np.sqrt(qa * 10)) and first["major_heading_deg"] == pytest.approx(0.0, abs=1e-6)
    assert first["semi_minor_m"] == pytest.approx(K95 * np.sqrt(qc * 10))
    # after the same length east, along and across have swapped for the second leg: a circle
    second = out[2]["ellipse"]
    assert second["semi_major_m"] == pytest.approx(K95 * np.sqrt((qa + qc) * 10))
    assert second["semi_minor_m"] == pytest.approx(second["semi_major_m"])


def test_growth_comes_from_the_drives_final_errors_or_a_documented_default():
    assert growth_from_residuals([0.4, -0.2], [0.1, 0.0], [20.0, 10.0]) == pytest.approx((0.006, 0.00025))
    assert growth_from_residuals([], [], []) == DEFAULT_GROWTH
    assert growth_from_residuals([0.0], [0.0], [10.0]) == (1e-4, 1e-4)  # a perfect drive is not certainty


def test_binned_means_for_the_plot():
    out = binned([0.1, 1.9, 2.1, 3.9, -0.5], [0.0, 0.2, 0.4, 0.4, -0.1], width_deg=2.0)
    assert out["slope_deg"] == [-1.0, 1.0, 3.0] and out["mean"] == [-0.1, 0.1, 0.4] and out["count"] == [1, 2, 2]


def test_a_short_drive_on_one_slope_fits_its_slip_there_and_no_curve():
    """One drive's measurements over 2 degrees say what slip is there, not how it changes: the fit of a
    line or a parabola through their noise predicted slip of +0.97 or -0.5 a few degrees away."""
    rng = np.random.default_rng(11)
    theta = rng.uniform(-6.0, -4.0, 300)
    fitted = fit_slip(theta, 0.08 + rng.normal(0, 0.05, theta.size))
    assert fitted.b == fitted.c == fitted.d == fitted.e == 0.0
    assert fitted.a == pytest.approx(0.08, abs=0.01)
    # a side spread over 5 degrees gets its slope term, and only over 10 its curvature
    wider = fit_slip(np.linspace(1, 6, 200), 0.01 * np.linspace(1, 6, 200))
    assert wider.b == pytest.approx(0.01) and wider.c == 0.0


def test_a_fitted_model_holds_its_slip_beyond_the_slopes_it_saw():
    model = fit_slip(np.linspace(0, 12, 100), 0.002 * np.linspace(0, 12, 100) ** 2)
    assert float(model.slip(25.0)) == pytest.approx(float(model.slip(12.0)))  # not 0.002 * 625 = 1.25
    assert float(model.slip(-8.0)) == pytest.approx(float(model.slip(0.0)))
