"""wits.physics.settle: the simulated rover at rest, against the analytic pose and the exact solver.

On a plane every wheel touches the same plane, so the body lies parallel to it whatever the contact
model: the pose follows from the plane's normal alone (design.md §3.6 signs). On the Gale DEM the
exact solver (§5.3) is the independent reference, with a loose bound (the benchmark has the table).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import wits
from wits.errors import InputError
from wits.physics import RoverModel, settle

M2020 = wits.rovers.get("m2020")
GALE = Path(__file__).parent / "data" / "gale" / "gale_dem_1m.tif"


def plane(grade_north: float, grade_east: float = 0.0, n: int = 60, cell: float = 0.5):
    """A plane z = grade_east·x + grade_north·y sampled at the cell centres."""
    c = (np.arange(n) + 0.5) * cell
    x, y = np.meshgrid(c, c[::-1])
    return wits.Terrain.from_array(grade_east * x + grade_north * y, cell_size=cell)


def analytic(grade_north: float, grade_east: float, heading_deg: float) -> tuple[float, float]:
    """(pitch, roll) of a body lying on the plane: x along the heading in the plane, z its normal."""
    n = np.array([-grade_east, -grade_north, 1.0]) / math.sqrt(1 + grade_east ** 2 + grade_north ** 2)
    h = math.radians(heading_deg)
    d = np.array([math.sin(h), math.cos(h), 0.0])
    d[2] = grade_east * d[0] + grade_north * d[1]
    x = d / np.linalg.norm(d)
    y = np.cross(n, x)
    return math.degrees(math.asin(x[2])), math.degrees(math.atan2(y[2], n[2]))


def test_flat_ground_is_the_nominal_pose():
    rm = RoverModel(plane(0.0), M2020)
    p = settle(rm, 15.0, 15.0, 123.0)
    assert p["at_rest"]
    assert p["z"] == pytest.approx(-M2020.ground_z, abs=0.003)   # 0.893 m, less the contacts' few mm
    for k in ("pitch_deg", "roll_deg", "rocker_left_deg", "bogie_left_deg", "bogie_right_deg"):
        assert abs(p[k]) < 0.02, k
    assert p["heading_deg"] == pytest.approx(123.0, abs=0.01)


@pytest.mark.parametrize("heading, pitch, roll", [(0, 5.711, 0.0), (90, 0.0, 5.711), (180, -5.711, 0.0),
                                                  (270, 0.0, -5.711)])
def test_a_plane_rising_10_percent_north(heading, pitch, roll):
    """design.md §3.6: heading 0 nose up; heading 90 the left side faces uphill (roll > 0: right side down)."""
    rm = RoverModel(plane(0.1), M2020)
    p = settle(rm, 15.0, 15.0, float(heading))
    assert p["at_rest"]
    assert p["pitch_deg"] == pytest.approx(pitch, abs=0.03)
    assert p["roll_deg"] == pytest.approx(roll, abs=0.03)
    for k in ("rocker_left_deg", "bogie_left_deg", "bogie_right_deg"):
        assert abs(p[k]) < 0.05, k


@pytest.mark.parametrize("north, east, heading", [(0.2, 0.0, 45.0), (-0.15, 0.25, 200.0), (0.3, -0.1, 300.0)])
def test_cross_slopes(north, east, heading):
    rm = RoverModel(plane(north, east), M2020)
    pitch, roll = analytic(north, east, heading)
    p = settle(rm, 15.0, 15.0, heading)
    assert p["pitch_deg"] == pytest.approx(pitch, abs=0.05)
    assert p["roll_deg"] == pytest.approx(roll, abs=0.05)
    assert abs(math.radians(p["rocker_left_deg"] + p["rocker_right_deg"])) < 1e-6


def test_off_the_model_is_refused():
    rm = RoverModel(plane(0.0), M2020, around=(10.0, 10.0, 12.0, 12.0))
    with pytest.raises(InputError) as err:
        settle(rm, 29.0, 29.0, 0.0)
    assert err.value.field == "x"
    with pytest.raises(InputError) as err:
        settle(rm, 11.0, float("nan"), 0.0)
    assert err.value.field == "y"


def test_settle_agrees_with_the_exact_solver_on_gale():
    """20 random valid poses on the real DEM; the bench's 200 have p95 ≤ 0.3° (pitch, roll) and ≤ 0.5° (links)."""
    terrain = wits.Terrain.open(GALE)
    rm = RoverModel(terrain, M2020)
    rng = np.random.default_rng(11)
    x0, y0, x1, y1 = terrain.bounds
    xs, ys, hs = rng.uniform(x0 + 5, x1 - 5, 80), rng.uniform(y0 + 5, y1 - 5, 80), rng.uniform(0, 360, 80)
    exact = wits.solve_poses(terrain, M2020, xs, ys, hs, mode="exact")
    keep = np.flatnonzero(((exact.flags & 3) == 0) & (exact.tilt_deg <= M2020.limits.tilt_deg))[:20]
    assert keep.size == 20
    diffs = {k: [] for k in ("pitch_deg", "roll_deg", "rocker_left_deg", "bogie_left_deg", "bogie_right_deg")}
    for i in keep:
        p = settle(rm, xs[i], ys[i], hs[i])
        for k in diffs:
            diffs[k].append(abs(p[k] - float(getattr(exact, k)[i])))
    assert np.percentile(diffs["pitch_deg"], 95) < 1.0
    assert np.percentile(diffs["roll_deg"], 95) < 1.0
    assert np.percentile(diffs["rocker_left_deg"], 95) < 2.0
    assert np.percentile(diffs["bogie_left_deg"] + diffs["bogie_right_deg"], 95) < 2.0
