"""A route becomes a command sequence (docs/commands.md): expected values from the route's geometry and
the rover's published numbers, not from the code's own answers."""
import math

import numpy as np
import pytest
from pydantic import ValidationError

import wits
from wits.commands import build_sequence, nominal_rates, sequence_for
from wits.traverse.settings import PlanSettings

FLAT = wits.Terrain.from_array(np.zeros((300, 300)), cell_size=0.1)   # 30 m x 30 m, origin at (0, 0)
L_ROUTE = [(5, 5), (5, 15), (15, 15)]                                   # north 10 m, then east 10 m


def test_the_preset_rates_are_the_published_speeds_and_the_pivot_rate_of_the_farthest_wheel():
    # NASA: m2020 0.042 m/s, MSL 0.04, MER 0.05, Sojourner 0.01; OSR: 31 rpm no-load on 0.075 m wheels.
    speeds = {"m2020": 0.042, "msl": 0.04, "mer": 0.05, "sojourner": 0.01, "osr": 31 / 60 * 2 * math.pi * 0.075}
    for key, speed in speeds.items():
        g = wits.rovers.get(key)
        assert g.drive_speed_mps == pytest.approx(speed, abs=5e-5)
    # m2020 from the URDF (chassis frame under the middle axle): rear axle x -1.07498, track 2.125; the
    # rocker pivot (the body origin) at x 0.30402. The rear corner wheel is the farthest from the origin.
    r_rear = math.hypot(-1.07498 - 0.30402, 2.125 / 2)
    assert wits.rovers.get("m2020").turn_rate_deg_s == pytest.approx(math.degrees(0.042 / r_rear), abs=1e-3)
    # OSR: the rear corner (x -0.267, half-track 0.184) about the pivot at x +0.0163.
    r_osr = math.hypot(-0.267 - 0.0163, 0.184)
    assert wits.rovers.get("osr").turn_rate_deg_s == pytest.approx(math.degrees(0.2435 / r_osr), abs=1e-3)


def test_an_l_shaped_route_is_a_drive_north_a_quarter_turn_clockwise_and_a_drive_east():
    seq = sequence_for(FLAT, "m2020", L_ROUTE, step=0.25, start_heading_deg=0.0)
    speed, rate = 0.042, wits.rovers.get("m2020").turn_rate_deg_s
    kinds = [(c.kind, c.leg) for c in seq.commands]
    assert kinds == [("drive", 0), ("turn", 1), ("drive", 1)]   # start heading 0 already faces north
    north, turn, east = seq.commands
    assert north.distance_m == pytest.approx(10.0) and north.speed_mps == speed
    assert north.duration_s == pytest.approx(10.0 / speed)
    assert (north.start.x, north.start.y, north.start.heading_deg, north.start.t_s) == (5, 5, 0, 0)
    assert (north.end.x, north.end.y, north.end.heading_deg) == (5, 15, 0)
    assert turn.angle_deg == pytest.approx(90.0) and turn.direction == "clockwise" and turn.waypoint == 1
    assert turn.duration_s == pytest.approx(90.0 / rate)
    assert (turn.start.x, turn.start.y, turn.start.heading_deg) == (5, 15, 0)
    assert (turn.end.x, turn.end.y, turn.end.heading_deg) == (5, 15, 90)
    assert turn.start.t_s == pytest.approx(10.0 / speed) and turn.end.t_s == pytest.approx(10 / speed + 90 / rate)
    assert east.end.t_s == pytest.approx(20.0 / speed + 90.0 / rate)
    assert (east.end.x, east.end.y, east.end.heading_deg) == (15, 15, 90)
    assert [c.index for c in seq.commands] == [0, 1, 2]
    t = seq.totals
    assert (t.distance_m, t.turn_deg, t.commands, t.turns, t.drives) == (pytest.approx(20.0), 90.0, 3, 1, 2)
    assert t.duration_s == pytest.approx(20.0 / speed + 90.0 / rate)
    assert t.worst_class == "safe" and t.failed_checks == 0
    assert seq.start == north.start and seq.end == east.end
    assert all(c.passed for cmd in seq.commands for c in cmd.checks)
    assert seq.primitives() == [{"kind": "drive", "distance_m": north.distance_m, "speed_mps": speed},
                                {"kind": "turn", "angle_deg": turn.angle_deg, "rate_deg_s": rate},
                                {"kind": "drive", "distance_m": east.distance_m, "speed_mps": speed}]


def test_a_turn_goes_the_short_way_round_north():
    leg10 = [(10, 5), (10 + math.sin(math.radians(10)), 5 + math.cos(math.radians(10)))]  # heading 10
    seq = sequence_for(FLAT, "msl", leg10, step=0.25, start_heading_deg=350.0)
    turn = seq.commands[0]
    assert turn.kind == "turn" and turn.angle_deg == pytest.approx(20.0) and turn.direction == "clockwise"
    assert turn.start.heading_deg == 350.0 and turn.end.heading_deg == pytest.approx(10.0)
    assert turn.duration_s == pytest.approx(20.0 / wits.rovers.get("msl").turn_rate_deg_s)
    leg350 = [(10, 5), (10 - math.sin(math.radians(10)), 5 + math.cos(math.radians(10)))]  # heading 350
    back = sequence_for(FLAT, "msl", leg350, step=0.25, start_heading_deg=10.0).commands[0]
    assert back.angle_deg == pytest.approx(-20.0) and back.direction == "counterclockwise"
    assert back.duration_s > 0


def test_the_start_heading_makes_a_first_turn_that_the_simulation_checks():
    with_start = wits.simulate(FLAT, "m2020", L_ROUTE, step=0.25, start_heading_deg=270.0)
    first = with_start.turns[0]
    assert (first["waypoint"], first["s"], first["from_heading_deg"], first["to_heading_deg"]) == (0, 0.0, 270.0, 0.0)
    assert first["angle_deg"] == pytest.approx(90.0)          # west to north: a quarter turn clockwise
    assert with_start.summary["turns"]["count"] == 2
    without = wits.simulate(FLAT, "m2020", L_ROUTE, step=0.25)
    assert [t["waypoint"] for t in without.turns] == [1]       # no start heading: no first turn
    seq = build_sequence(with_start, "m2020", L_ROUTE, 270.0)
    assert [c.kind for c in seq.commands] == ["turn", "drive", "turn", "drive"]
    assert seq.start.heading_deg == 270.0 and seq.start_heading_deg == 270.0
    # A simulation without the start heading has not checked that turn: refused, naming it.
    with pytest.raises(wits.InputError) as e:
        build_sequence(without, "m2020", L_ROUTE, 270.0)
    assert e.value.field == "start_heading_deg"


def test_a_turn_under_half_a_degree_is_not_commanded():
    seq = sequence_for(FLAT, "m2020", L_ROUTE, step=0.25, start_heading_deg=359.7)
    assert [c.kind for c in seq.commands] == ["drive", "turn", "drive"]
    assert seq.start.heading_deg == pytest.approx(359.7)


def test_a_hazard_on_the_second_leg_fails_that_drive_only():
    rock = [wits.Hazard(x=10, y=15, radius=0.5)]   # on the line of the east leg
    seq = sequence_for(FLAT, "m2020", L_ROUTE, rock, step=0.1, start_heading_deg=0.0)
    north, turn, east = seq.commands
    # The rock's centre is inside the east leg's footprint: margin 0 - radius (docs/design.md §6.5).
    assert east.hazard_class == "collision" and east.margin_m == pytest.approx(-0.5)
    assert [(c.name, c.passed) for c in east.checks] == [("hazard_margin", False), ("pose_limits", True)]
    assert "collision" in east.checks[0].detail and "hazard 0" in east.checks[0].detail
    # The north leg ends with its front 1.1435 m past y = 15 at x 5 +- 1.3845: 10 - 6.3845 - 0.5 from it.
    assert north.hazard_class == "safe" and north.margin_m == pytest.approx(10 - 6.3845 - 0.5, abs=0.01)
    # Turning from north to east at (5, 15), the front right corner (1.1435, -1.3845 in the body) points
    # due east at the rock on the way, 5 - hypot(1.1435, 1.3845) - 0.5 from it.
    assert turn.hazard_class == "safe" and turn.margin_m == pytest.approx(5 - math.hypot(1.1435, 1.3845) - 0.5,
                                                                          abs=0.01)
    assert seq.totals.worst_class == "collision" and seq.totals.failed_checks == 1


def test_a_slope_steeper_than_the_tilt_limit_fails_every_pose_check():
    x = np.arange(300) * 0.1
    steep = wits.Terrain.from_array(np.tile(np.tan(np.radians(35)) * x, (300, 1)), cell_size=0.1)  # 35 deg up east
    seq = sequence_for(steep, "m2020", L_ROUTE, step=0.25, start_heading_deg=0.0)
    for command in seq.commands:
        assert "tilt" in command.flags
        check = {c.name: c for c in command.checks}["pose_limits"]
        assert not check.passed and "tilt" in check.detail
    assert seq.totals.failed_checks == 3


def test_a_rover_without_a_speed_cannot_be_commanded_and_a_missing_rate_is_derived():
    custom = wits.rovers.get("m2020").model_dump()
    del custom["drive_speed_mps"], custom["turn_rate_deg_s"]
    custom["key"] = "mine"
    with pytest.raises(wits.InputError) as e:
        sequence_for(FLAT, custom, L_ROUTE, step=0.25)
    assert e.value.field == "rover.drive_speed_mps"
    custom["drive_speed_mps"] = 0.1
    speed, rate = nominal_rates(wits.rovers.from_json(custom))
    assert (speed, rate) == (0.1, pytest.approx(math.degrees(0.1 / math.hypot(-1.07498 - 0.30402, 1.0625))))


def test_bad_start_headings_and_routes_are_refused_naming_the_field():
    with pytest.raises(ValidationError):
        PlanSettings(start_heading_deg=360.0)
    with pytest.raises(ValidationError):
        PlanSettings(start_heading_deg=-1.0)
    assert PlanSettings().start_heading_deg is None
    with pytest.raises(wits.InputError) as e:
        wits.simulate(FLAT, "m2020", L_ROUTE, step=0.25, start_heading_deg=float("nan"))
    assert e.value.field == "start_heading_deg"
    with pytest.raises(wits.InputError) as e:
        sequence_for(FLAT, "m2020", [(5, 5), (5, 5)], step=0.25)
    assert e.value.field == "waypoints"
