"""Predicted against executed (wits.residuals): residuals of drives whose offsets are known by construction."""
import numpy as np
import pytest

from wits.errors import InputError
from wits.residuals import Schedule, compare, project_onto_path, wrap_deg


def _l_path(step=0.05):
    """North 10 m from (0, 0), then east 10 m: the plan's samples with the pose columns."""
    s = np.arange(0.0, 20.0 + step / 2, step)
    x = np.where(s <= 10, 0.0, s - 10)
    y = np.where(s <= 10, s, 10.0)
    heading = np.where(s < 10, 0.0, 90.0)
    return {"s": s, "x": x, "y": y, "heading_deg": heading, "pitch_deg": 0.3 * s, "roll_deg": -0.1 * s,
            "rocker_left_deg": np.sin(s), "rocker_right_deg": -np.sin(s),
            "bogie_left_deg": np.cos(s), "bogie_right_deg": -np.cos(s)}


def test_the_offset_left_of_the_direction_of_travel_is_positive_on_every_heading():
    plan = _l_path()
    # northward leg: west (x < 0) is left; eastward leg: north (y > 10) is left
    s, cross, heading = project_onto_path(plan["x"], plan["y"], [-0.3, 0.4, 5.0, 5.0], [5.0, 5.0, 10.2, 9.5])
    np.testing.assert_allclose(s, [5.0, 5.0, 15.0, 15.0], atol=1e-9)
    np.testing.assert_allclose(cross, [0.3, -0.4, 0.2, -0.5], atol=1e-9)
    np.testing.assert_allclose(heading, [0.0, 0.0, 90.0, 90.0])


def test_a_hairpin_puts_each_point_on_its_own_leg_not_on_the_nearest_vertex_of_the_other():
    # out north along x = 0, back south along x = 1: a point at x = 0.9 lies on the way back
    out = np.arange(0.0, 10.01, 0.5)
    px = np.r_[np.zeros(len(out)), np.ones(len(out))]
    py = np.r_[out, out[::-1]]
    s, cross, heading = project_onto_path(px, py, [0.9, 0.1], [4.0, 4.0])
    # the way back starts at s = 10 + 1 (the 1 m step across) and runs south from y = 10
    np.testing.assert_allclose(s, [11.0 + 6.0, 4.0], atol=1e-9)
    np.testing.assert_allclose(cross, [-0.1, -0.1], atol=1e-9)  # heading south, west is the right-hand side
    np.testing.assert_allclose(heading, [180.0, 0.0])


def test_a_drive_that_falls_short_and_drifts_left_shows_both_and_its_final_error():
    plan = _l_path()
    # predicted: 10 m north in 100 s, a 90 deg clockwise turn in 9 s, 10 m east in 100 s
    sched = Schedule(t_s=[0, 100, 109, 209], s=[0, 10, 10, 20], heading_deg=[0, 0, 90, 90])
    t = np.arange(0.0, 100.0, 0.1)
    drive = {"t_s": t, "x": np.full(len(t), -0.25), "y": 0.098 * t, "heading_deg": np.full(len(t), 359.0)}
    drive.update({k: np.interp(0.098 * t, plan["s"], plan[k]) + 0.5 for k in
                  ("pitch_deg", "roll_deg", "rocker_left_deg", "rocker_right_deg", "bogie_left_deg", "bogie_right_deg")})
    result = compare(drive, plan, sched)
    col = result.columns
    np.testing.assert_allclose(col["along_m"], -0.002 * t, atol=1e-9)  # 2 % short at every instant
    np.testing.assert_allclose(col["cross_m"], 0.25, atol=1e-9)
    np.testing.assert_allclose(col["heading_deg"], -1.0, atol=1e-9)
    for name in ("pitch_deg", "roll_deg", "rocker_left_deg", "bogie_right_deg"):
        assert result.summary[name]["rms"] == pytest.approx(0.5, abs=1e-6)
        assert result.summary[name]["samples"] == len(t)
    assert result.summary["cross_m"]["max_abs"] == pytest.approx(0.25)
    # it stopped at (−0.25, 9.7902) while the plan ends at (10, 10), facing east: short, and to its right
    end = result.final
    assert end["position_error_m"] == pytest.approx(np.hypot(10.25, 10 - 0.098 * 99.9))
    assert end["along_m"] == pytest.approx(-10.25) and end["cross_m"] == pytest.approx(0.098 * 99.9 - 10)
    assert end["heading_deg"] == pytest.approx(-91.0)


def test_poses_are_not_compared_while_the_rover_turns_in_place():
    plan = _l_path()
    t = np.linspace(0, 9, 10)
    # the turn at the corner (s = 10): the heading sweeps 0 -> 90 while the position holds
    drive = {"t_s": t, "x": np.zeros(10), "y": np.full(10, 10.0), "heading_deg": np.linspace(0, 90, 10),
             "pitch_deg": np.full(10, 3.0)}
    result = compare(drive, plan, Schedule(t_s=[0, 9], s=[10, 10], heading_deg=[0, 90]))
    np.testing.assert_allclose(result.columns["heading_deg"], 0.0, atol=1e-9)  # it turned as scheduled
    compared = np.isfinite(result.columns["pitch_deg"])
    # only the samples facing (within 5 deg of) the path's heading at the corner are compared: the
    # corner belongs to both legs, so one end of the sweep or the other
    assert 1 <= compared.sum() <= 2 and (compared[0] or compared[-1]) and not compared[3:7].any()
    assert result.summary["roll_deg"]["samples"] == 0 and result.summary["roll_deg"]["rms"] is None


def test_without_a_schedule_the_along_track_error_is_only_the_final_one():
    plan = _l_path()
    drive = {"t_s": np.array([0.0, 1.0]), "x": np.array([0.0, 9.0]), "y": np.array([0.0, 10.0]),
             "heading_deg": np.array([0.0, 90.0])}
    result = compare(drive, plan)
    assert np.isnan(result.columns["along_m"]).all() and result.summary["along_m"]["samples"] == 0
    assert result.final["along_m"] == pytest.approx(-1.0)


def test_headings_wrap_into_the_half_open_interval():
    np.testing.assert_allclose(wrap_deg([359.0 - 1.0, 1.0 - 359.0, 180.0, -180.0]), [-2.0, 2.0, 180.0, 180.0])


@pytest.mark.parametrize("executed,field", [
    ({"t_s": [0.0], "x": [0.0], "y": [0.0]}, "executed.heading_deg"),
    ({"t_s": [0.0, 1.0], "x": [0.0], "y": [0.0, 1.0], "heading_deg": [0.0, 0.0]}, "executed"),
    ({"t_s": [0.0, 1.0], "x": [0.0, np.nan], "y": [0.0, 1.0], "heading_deg": [0.0, 0.0]}, "executed"),
])
def test_bad_columns_name_what_is_wrong(executed, field):
    with pytest.raises(InputError) as err:
        compare(executed, _l_path())
    assert err.value.field == field


def test_a_schedule_of_a_command_sequence_turns_the_way_the_rover_turns():
    cmds = [{"kind": "drive", "distance_m": 5.0, "start": {"t_s": 0.0, "heading_deg": 350.0},
             "end": {"t_s": 50.0, "heading_deg": 350.0}},
            {"kind": "turn", "angle_deg": 20.0, "start": {"t_s": 50.0, "heading_deg": 350.0},
             "end": {"t_s": 52.0, "heading_deg": 10.0}}]
    sched = Schedule.from_commands(cmds)
    s, h = sched.at(np.array([25.0, 51.0, 60.0]))
    np.testing.assert_allclose(s, [2.5, 5.0, 5.0])
    np.testing.assert_allclose(h, [350.0, 0.0, 10.0])
    with pytest.raises(InputError) as err:
        Schedule.from_commands([{"kind": "hop", "start": {"t_s": 0, "heading_deg": 0}, "end": {"t_s": 1, "heading_deg": 0}}])
    assert err.value.field == "commands[0].kind"


def test_with_the_odometry_a_rover_that_paused_is_not_behind_only_one_that_slipped():
    plan = _l_path()
    t = np.arange(0.0, 120.0, 0.1)
    moving = np.clip(t - 20.0, 0.0, None)  # it waited 20 s before moving off, then drove at 0.1 m/s
    odo = np.minimum(0.1 * moving, 10.0)
    drive = {"t_s": t, "x": np.zeros(len(t)), "y": 0.97 * odo, "heading_deg": np.zeros(len(t))}  # 3 % slip
    timed = compare(drive, plan, Schedule(t_s=[0, 100], s=[0, 10], heading_deg=[0, 0]))
    by_odometry = compare(drive, plan, Schedule(t_s=[0, 100], s=[0, 10], heading_deg=[0, 0]), progress=odo)
    assert timed.summary["along_m"]["max_abs"] > 1.9  # by the clock it is 2 m behind
    np.testing.assert_allclose(by_odometry.columns["along_m"], -0.03 * odo, atol=1e-9)
    # the heading is compared while it drives, not while it stands
    standing = np.isnan(by_odometry.columns["heading_deg"])
    assert standing[t < 19.4].all() and not standing[(t > 21) & (t < 99)].any()
