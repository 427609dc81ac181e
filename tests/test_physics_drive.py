"""wits.physics.drive: the simulated rover executing turn and drive primitives (loop.md B), its telemetry (C).

Speeds are above m2020's 0.042 m/s so that the tests take seconds; what is checked (the odometry's
distance, the heading held, slip growing with slope, a turn's end heading) does not depend on it.
"""
from __future__ import annotations

import math
import time

import numpy as np
import pytest

import wits
from wits.errors import Cancelled, InputError
from wits.physics import RoverModel, drive
from wits.physics.driving import PROGRESS_EVERY_S
from wits.physics.record import COLUMNS
from wits.rover.geometry import WHEEL_NAMES
from wits.telemetry import Telemetry

M2020 = wits.rovers.get("m2020")


def plane(grade_north: float, n: int = 40, cell: float = 0.5):
    c = (np.arange(n) + 0.5) * cell
    return wits.Terrain.from_array(np.tile((grade_north * c[::-1])[:, None], (1, n)), cell_size=cell)


def travelled(cols) -> float:
    return math.hypot(cols["x"][-1] - cols["x"][0], cols["y"][-1] - cols["y"][0])


def test_ten_metres_on_flat_ground():
    rm = RoverModel(plane(0.0, n=32), M2020)
    cols = drive(rm, (8.0, 2.5, 0.0), [{"kind": "drive", "distance_m": 10.0, "speed_mps": 0.2}])
    assert travelled(cols) == pytest.approx(10.0, rel=0.01)
    assert abs(cols["x"][-1] - 8.0) < 0.05                     # straight north
    assert np.abs(((cols["heading_deg"] + 180) % 360) - 180).max() < 0.5
    # Every column of section C, one row per 0.1 s, and the telemetry package takes it as it is.
    assert set(cols) == set(COLUMNS)
    assert {f"wheel_rate_{w}_deg_s" for w in WHEEL_NAMES} | {f"slip_{w}" for w in WHEEL_NAMES} <= set(cols)
    assert np.diff(cols["t_s"]).max() <= 0.1 + 1e-9 and (np.diff(cols["t_s"]) > 0).all()
    Telemetry.from_columns(cols)
    # Mid-drive the wheels turn at 0.2 m/s over their radius, and hardly slip on flat ground.
    mid = slice(len(cols["t_s"]) // 4, len(cols["t_s"]) // 2)
    rate = math.degrees(0.2 / M2020.wheel_radius)
    for w in WHEEL_NAMES:
        assert np.median(cols[f"wheel_rate_{w}_deg_s"][mid]) == pytest.approx(rate, rel=0.01)
        assert abs(np.nanmedian(cols[f"slip_{w}"][mid])) < 0.01


def test_the_shortfall_grows_with_slope():
    """Uphill on planes of 0°, 10° and 20°: the odometry's 3 m is executed, the ground travelled falls short."""
    shortfall, slip = [], []
    for deg in (0.0, 10.0, 20.0):
        rm = RoverModel(plane(math.tan(math.radians(deg))), M2020)
        cols = drive(rm, (10.0, 4.0, 0.0), [{"kind": "drive", "distance_m": 3.0, "speed_mps": 0.1}])
        assert np.median(cols["pitch_deg"]) == pytest.approx(deg, abs=0.1)
        shortfall.append(3.0 - travelled(cols))
        slip.append(float(np.nanmedian(cols["slip_left_middle"])))
    assert abs(shortfall[0]) < 0.05
    assert shortfall[0] < shortfall[1] < shortfall[2]
    assert slip[0] < slip[1] < slip[2] and slip[2] > 0.01
    # The wheels' slip, row by row, accounts for the whole drive's shortfall against its odometry.
    for short, s in zip(shortfall, slip):
        assert s == pytest.approx(short / 3.0, abs=0.01)


@pytest.mark.parametrize("angle", [90.0, -45.0])
def test_a_turn_in_place(angle):
    """+90 is clockwise (§3.4): from heading 10 to 100; −45 counter-clockwise to 325."""
    rm = RoverModel(plane(0.0, n=24), M2020)
    told = []
    cols = drive(rm, (6.0, 6.0, 10.0), [{"kind": "turn", "angle_deg": angle, "rate_deg_s": 6.0}],
                 progress=told.append)
    assert told[-1] == 1.0 and max(told[:-1]) > 0.5   # the turn's progress, not a sixth of it
    end = (10.0 + angle) % 360
    assert abs(((cols["heading_deg"][-1] - end + 180) % 360) - 180) < 2.0
    assert math.hypot(cols["x"][-1] - 6.0, cols["y"][-1] - 6.0) < 0.2  # in place (the middle wheels scrub)
    Telemetry.from_columns(cols)


def test_progress_and_cancel():
    rm = RoverModel(plane(0.0, n=32), M2020)
    calls = []
    started = time.monotonic()
    drive(rm, (8.0, 3.0, 0.0), [{"kind": "drive", "distance_m": 3.0, "speed_mps": 0.2}],
          progress=lambda f: calls.append((time.monotonic(), f)))
    took = time.monotonic() - started
    fractions = [f for _, f in calls]
    assert fractions[-1] == 1.0 and fractions == sorted(fractions)
    # Told at least every second from the start. On a quiet machine these 15 s of driving take less
    # than one progress period (0.25 s): then the end is all there is to tell.
    assert np.diff([started] + [t for t, _ in calls]).max() < 1.0
    if took > 2 * PROGRESS_EVERY_S:
        assert len(fractions) >= 2, (took, fractions)
    flipped = []

    def cancelled():
        if not flipped and calls and time.monotonic() - calls[0][0] > 0:
            flipped.append(time.monotonic())
        return bool(flipped) and time.monotonic() - flipped[0] > 0.3

    calls.clear()
    calls.append((time.monotonic(), 0.0))
    with pytest.raises(Cancelled):
        drive(rm, (8.0, 3.0, 0.0), [{"kind": "drive", "distance_m": 50.0, "speed_mps": 0.042}],
              cancelled=cancelled)
    assert time.monotonic() - flipped[0] < 0.3 + 1.0


@pytest.mark.parametrize("commands, field", [
    ([{"kind": "hop"}], "commands[0].kind"),
    ([{"kind": "drive", "distance_m": 1.0, "speed_mps": 0.0}], "commands[0].speed_mps"),
    ([{"kind": "turn", "rate_deg_s": 1.0}], "commands[0].angle_deg"),
    ([{"kind": "turn", "angle_deg": float("inf")}], "commands[0].angle_deg"),
    ("drive 3 m", "commands"),
])
def test_bad_commands_name_their_field(commands, field):
    rm = RoverModel(plane(0.0, n=24), M2020)
    with pytest.raises(InputError) as err:
        drive(rm, (6.0, 6.0, 0.0), commands)
    assert err.value.field == field


def test_rate_below_ten_hz_is_refused():
    rm = RoverModel(plane(0.0, n=24), M2020)
    with pytest.raises(InputError) as err:
        drive(rm, (6.0, 6.0, 0.0), [], rate_hz=5.0)
    assert err.value.field == "rate_hz"


def test_leaving_the_modelled_terrain_is_an_error():
    """A drive beyond the box the model was built around stops with an error naming `around`."""
    t = plane(0.0, n=60)                       # 30 m
    rm = RoverModel(t, M2020, around=(10.0, 5.0, 11.0, 8.0))   # the field ends ~5 m beyond the box
    with pytest.raises(InputError) as err:
        drive(rm, (10.5, 6.0, 0.0), [{"kind": "drive", "distance_m": 12.0, "speed_mps": 0.5}])
    assert err.value.field == "around" and "left the terrain" in err.value.message
