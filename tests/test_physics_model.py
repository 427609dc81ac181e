"""The MuJoCo model of wits.physics against the rover preset and the DEM it is built from.

Expected values come from the preset's own numbers (design.md §4) and from the DEM's cells, read by
MuJoCo's own ray caster: nothing here is the model's answer copied back.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

import wits
from wits.errors import InputError, TerrainError
from wits.physics import RoverModel, settle
from wits.physics.state import place, wheel_centres

M2020 = wits.rovers.get("m2020")


def flat(n=40, cell=0.25):
    return wits.Terrain.from_array(np.zeros((n, n)), cell_size=cell)


@pytest.mark.parametrize("key", ["m2020", "osr"])
def test_links_and_wheels_are_the_presets(key):
    """At heading 90 (body x east, y north), every joint at 0: pivots and axles where the preset puts them."""
    rover = wits.rovers.get(key)
    rm = RoverModel(flat(), rover)
    place(rm, 5.0, 5.0, 2.0, 90.0)
    origin = np.array([5.0, 5.0, 2.0])
    got = wheel_centres(rm) - origin
    assert np.abs(got - rover.wheel_positions()).max() < 1e-9
    d = rm.data
    for side, sign in (("left", 1), ("right", -1)):
        rocker = np.array(rm.to_world(*d.xpos[rm.model.body(f"rocker_{side}").id])) - origin
        bogie = np.array(rm.to_world(*d.xpos[rm.model.body(f"bogie_{side}").id])) - origin
        assert np.abs(rocker - [0.0, sign * rover.rocker_pivot_y, 0.0]).max() < 1e-9
        assert np.abs(bogie - [rover.bogie_pivot.x, sign * rover.rocker_pivot_y, rover.bogie_pivot.z]).max() < 1e-9
    # Link lengths: rocker pivot to its own wheel and to the bogie pivot, bogie pivot to its wheels.
    w = rover.wheels
    own, carried = (w.front, (w.middle, w.rear)) if rover.bogie_carries == "middle_rear" else (w.rear, (w.front, w.middle))
    left = got[:3]
    own_i = 0 if own is w.front else 2
    assert math.dist(left[own_i][[0, 2]], (0.0, 0.0)) == pytest.approx(math.hypot(own.x, own.z), abs=1e-9)
    for a in carried:
        i = {id(w.front): 0, id(w.middle): 1, id(w.rear): 2}[id(a)]
        assert math.dist(left[i][[0, 2]], (rover.bogie_pivot.x, rover.bogie_pivot.z)) == pytest.approx(
            math.hypot(a.x - rover.bogie_pivot.x, a.z - rover.bogie_pivot.z), abs=1e-9)


def test_masses_add_up_to_the_rover():
    rm = RoverModel(flat(), M2020)
    assert rm.model.body_subtreemass[rm.model.body("chassis").id] == pytest.approx(1025.0, abs=1e-6)


def test_the_field_is_the_dem_at_its_own_cells():
    """Vertex spacing = cell size (never decimated); a ray down at each cell centre meets that cell's height."""
    rng = np.random.default_rng(3)
    z = rng.uniform(0.0, 2.0, (30, 24))
    t = wits.Terrain.from_array(z, cell_size=(0.5, 0.4), origin=(100.0, 300.0))
    rm = RoverModel(t, M2020, around=(104.0, 291.0, 106.0, 294.0))
    m = rm.model
    size = m.hfield_size[0]
    assert 2 * size[0] / (m.hfield_ncol[0] - 1) == pytest.approx(0.5)
    assert 2 * size[1] / (m.hfield_nrow[0] - 1) == pytest.approx(0.4)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    terrain_id = m.geom("terrain").id
    geomid = np.zeros(1, dtype=np.int32)
    for r in range(t.shape[0]):
        for c in range(t.shape[1]):
            x, y = 100.0 + (c + 0.5) * 0.5, 300.0 - (r + 0.5) * 0.4
            lx, ly = rm.to_local(x, y)
            if not (0 <= lx <= 2 * size[0] and 0 <= ly <= 2 * size[1]):
                continue
            top = 10.0
            dist = mujoco.mj_ray(m, d, np.array([lx, ly, top]), np.array([0.0, 0.0, -1.0]), None, 1, -1, geomid)
            assert geomid[0] == terrain_id
            assert top - dist + rm.origin[2] == pytest.approx(z[r, c], abs=1e-5)


def test_nodata_around_the_route_is_refused():
    z = np.zeros((80, 80))
    z[40, 44] = np.nan                    # x 11.1, y 9.9
    z[2, 77] = np.nan                     # x 19.4, y 19.4
    t = wits.Terrain.from_array(z, cell_size=0.25)
    with pytest.raises(TerrainError) as err:
        RoverModel(t, M2020, around=(8.0, 8.0, 12.0, 12.0))
    assert err.value.field == "around" and "1 nodata cell" in err.value.message and "x=11.12, y=9.88" in err.value.message
    far = RoverModel(t, M2020, around=(2.0, 2.0, 3.0, 3.0))  # the field stops short of both holes
    assert np.isfinite(far.heights).all()


@pytest.mark.parametrize("bad", [{"soil_friction": 0.0}, {"soil_friction": float("nan")}, {"gravity": -1.0},
                                 {"around": (5.0, 5.0, 1.0, 1.0)}])
def test_bad_arguments_name_their_field(bad):
    with pytest.raises(InputError) as err:
        RoverModel(flat(), M2020, **bad)
    assert err.value.field == next(iter(bad))


def test_the_differential_couples_the_rockers():
    """On uneven ground the rockers turn, and rocker_right = −rocker_left within 1e-6 rad."""
    n, cell = 60, 0.1
    xs = (np.arange(n) + 0.5) * cell
    z = 0.08 * np.exp(-((xs[None, :] - 1.9) ** 2 + (xs[::-1, None] - 3.9) ** 2) / (2 * 0.25 ** 2))
    rm = RoverModel(wits.Terrain.from_array(z, cell_size=cell), M2020)
    pose = settle(rm, 3.0, 3.0, 0.0)  # the bump under the left front wheel (x 1.94, y 3.88)
    assert abs(pose["rocker_left_deg"]) > 0.3
    assert abs(math.radians(pose["rocker_left_deg"] + pose["rocker_right_deg"])) < 1e-6


def test_mujoco_s_warnings_go_to_the_log_not_to_a_file_in_the_working_directory(tmp_path, monkeypatch, caplog):
    """MuJoCo's default handler appends to MUJOCO_LOG.TXT where the process stands (a server's working
    directory: no stray files, docs/security.md)."""
    monkeypatch.chdir(tmp_path)
    rm = RoverModel(wits.Terrain.from_array(np.zeros((40, 40)), cell_size=0.25), wits.rovers.get("m2020"))
    rm.data.qvel[:] = 1e12  # a state MuJoCo calls unstable
    with caplog.at_level("WARNING", logger="wits.physics"):
        mujoco.mj_step(rm.model, rm.data)
    assert list(tmp_path.iterdir()) == []
    assert any("unstable" in r.getMessage() for r in caplog.records)
