"""Every invalid input to the public API raises a wits.WitsError naming the field.

Never a numpy warning (warnings are errors here), an IndexError, a TypeError
or a bare ValueError from deep inside: a CLI, the REST layer or a UI can point
at ``err.field``.
"""
from __future__ import annotations

import copy
import json
import warnings

import numpy as np
import pytest

import wits

FLAT = wits.Terrain.from_array(np.zeros((200, 200)), cell_size=0.1)
M2020 = wits.rovers.get("m2020")
WPS = [(5.0, 10.0), (15.0, 10.0)]
NAN, INF = float("nan"), float("inf")


def raised(fn) -> BaseException:
    """Call ``fn`` with warnings as errors and return what it raised (fail if nothing)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            fn()
        except BaseException as exc:  # noqa: BLE001 - we classify it below
            return exc
    pytest.fail("no error raised")


def check(fn, field, cls=wits.WitsError):
    exc = raised(fn)
    assert not isinstance(exc, (Warning, IndexError, TypeError)), f"{type(exc).__name__}: {exc}"
    assert isinstance(exc, cls), f"{type(exc).__module__}.{type(exc).__name__}: {exc}"
    assert exc.field == field, f"field {exc.field!r}, expected {field!r} ({exc})"
    assert str(exc) and exc.message
    return exc


def sim(**kw):
    args = dict(terrain=FLAT, rover="m2020", waypoints=WPS, hazards=(), step=0.1)
    args.update(kw)
    return lambda: wits.simulate(**args)


# -- wits.simulate -------------------------------------------------------------
SIMULATE_CASES = {
    "one waypoint": (sim(waypoints=[(1.0, 1.0)]), "waypoints"),
    "no waypoints": (sim(waypoints=[]), "waypoints"),
    "None waypoints": (sim(waypoints=None), "waypoints"),
    "duplicate-only waypoints": (sim(waypoints=[(3.0, 4.0)] * 3), "waypoints"),
    "NaN in waypoints": (sim(waypoints=[(5.0, NAN), (15.0, 10.0)]), "waypoints"),
    "inf in waypoints": (sim(waypoints=[(5.0, 10.0), (INF, 10.0)]), "waypoints"),
    "ragged waypoints": (sim(waypoints=[(5.0, 10.0), (15.0,)]), "waypoints"),
    "3-D waypoints": (sim(waypoints=[(5.0, 10.0, 0.0), (15.0, 10.0, 0.0)]), "waypoints"),
    "text waypoints": (sim(waypoints="5,10;15,10"), "waypoints"),
    "hazard radius 0": (sim(hazards=[{"x": 8.0, "y": 10.0, "radius": 0.0}]), "hazards[0].radius"),
    "radius < 0": (sim(hazards=[{"x": 8, "y": 10, "radius": 1}, {"x": 8, "y": 9, "radius": -1}]), "hazards[1].radius"),
    "hazard NaN x": (sim(hazards=[{"x": NAN, "y": 10.0, "radius": 1.0}]), "hazards[0].x"),
    "hazard inf y": (sim(hazards=[{"x": 8.0, "y": INF, "radius": 1.0}]), "hazards[0].y"),
    "hazard NaN z": (sim(hazards=[{"x": 8.0, "y": 10.0, "radius": 1.0, "z": NAN}]), "hazards[0].z"),
    "hazard without radius": (sim(hazards=[{"x": 8.0, "y": 10.0}]), "hazards[0].radius"),
    "hazard not a mapping": (sim(hazards=[5]), "hazards[0]"),
    "hazards not a list": (sim(hazards=5), "hazards"),   # leaks TypeError: 'int' object is not iterable
    "safe == collision": (sim(safe_distance=0.3, collision_distance=0.3), "safe_distance"),
    "safe < collision": (sim(safe_distance=0.1, collision_distance=0.3), "safe_distance"),
    "safe NaN": (sim(safe_distance=NAN), "safe_distance"),
    "collision inf": (sim(collision_distance=-INF), "collision_distance"),
    "step 0": (sim(step=0.0), "step"),
    "step < 0": (sim(step=-0.1), "step"),
    "step NaN": (sim(step=NAN), "step"),
    "step inf": (sim(step=INF), "step"),
    "step None": (sim(step=None), "step"),
    "step absurdly small": (sim(step=1e-12), "step"),
    "unknown mode": (sim(mode="fast"), "mode"),
    "mode None": (sim(mode=None), "mode"),
    "unknown rover key": (sim(rover="curiosity-2"), "rover"),
    "rover None": (sim(rover=None), "rover"),
    "terrain not a Terrain": (sim(terrain=np.zeros((10, 10))), "terrain"),
    "rovers.get unknown key": (lambda: wits.rovers.get("curiosity-2"), "rover"),
}


@pytest.mark.parametrize("case", list(SIMULATE_CASES))
def test_simulate_refuses(case):
    fn, field = SIMULATE_CASES[case]
    check(fn, field, wits.InputError)


@pytest.mark.parametrize("kw, field", [({"x": 1.0, "y": 1.0, "radius": 0.0}, "radius"),
                                       ({"x": 1.0, "y": 1.0, "radius": -2.0}, "radius"),
                                       ({"x": NAN, "y": 1.0, "radius": 1.0}, "x")])
def test_hazard_constructor_refuses(kw, field):
    """``wits.Hazard`` is public API (docs/design.md §7); building a bad one should raise a WitsError too."""
    check(lambda: wits.Hazard(**kw), field, wits.InputError)


def refused_or_answered(fn, fields):
    """Either a WitsError naming one of ``fields`` (returns None), or ``fn()``'s answer; never a crash or warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            return fn()
        except wits.WitsError as exc:
            assert exc.field in fields, exc
            return None


@pytest.mark.parametrize("kw, fields", [
    ({"waypoints": [(-1e308, 0.0), (1e308, 0.0)]}, {"waypoints", "step"}),   # the leg length overflows
    ({"step": 5e-324}, {"step"}),                                             # L / step overflows
    ({"hazards": [{"x": 1e200, "y": 0.0, "radius": 1.0}]}, {"hazards[0].x"}),
    ({"hazards": [{"x": 10, "y": 12.5, "radius": 0.5}, {"x": 0, "y": 2e154, "radius": 1}]}, {"hazards[1].y"}),
])
def test_absurd_but_finite_numbers(kw, fields):
    """A zone 1e200 m off may simply be far (safe), but a cKDTree 'no neighbour' index must not leak."""
    r = refused_or_answered(sim(**kw), fields)
    assert r is None or (kw.get("hazards") and np.isfinite(r.samples.margin_m).all())


# -- wits.solve_poses ------------------------------------------------------------
def poses(x, y, h, rover=M2020, ground=FLAT, **kw):
    return lambda: wits.solve_poses(ground, rover, x, y, h, **kw)


POSE_CASES = {
    "NaN x": (poses([5.0, NAN], [5.0, 5.0], [0.0, 0.0]), "x"),
    "inf y": (poses([5.0], [INF], [0.0]), "y"),
    "NaN heading": (poses([5.0], [5.0], [NAN]), "heading_deg"),
    "heading shape": (poses([5.0, 6.0, 7.0], [5.0, 5.0, 5.0], [0.0, 0.0]), "heading_deg"),
    "text x": (poses(["a"], [5.0], [0.0]), "x"),
    "rover key instead of geometry": (poses([5.0], [5.0], [0.0], rover="m2020"), "rover"),
    "unknown mode": (poses([5.0], [5.0], [0.0], mode="fast"), "mode"),
    "terrain not a Terrain": (poses([5.0], [5.0], [0.0], ground=None), "terrain"),
}


@pytest.mark.parametrize("case", list(POSE_CASES))
def test_solve_poses_refuses(case):
    fn, field = POSE_CASES[case]
    check(fn, field, wits.InputError)


@pytest.mark.parametrize("x, y, heading", [([5.0, 6.0, 7.0], [5.0, 5.0, 5.0, 5.0], 0.0),
                                           ([5.0, 6.0], [5.0, 5.0, 5.0], [0.0, 0.0, 0.0])])
def test_solve_poses_mismatched_xy_names_x_or_y(x, y, heading):
    """When x and y disagree (heading broadcasts fine) the error must not blame heading_deg."""
    exc = raised(poses(x, y, heading))
    assert isinstance(exc, wits.InputError), repr(exc)
    assert exc.field in {"x", "y"}, f"field {exc.field!r}: {exc}"


# -- wits.Terrain.from_array -------------------------------------------------------
def terrain(z, cell_size=1.0, **kw):
    return lambda: wits.Terrain.from_array(z, cell_size=cell_size, **kw)


Z4 = np.zeros((4, 4))
TERRAIN_CASES = {
    "1-D heights": (terrain(np.zeros(5)), "z", wits.InputError),
    "3-D heights": (terrain(np.zeros((2, 2, 2))), "z", wits.InputError),
    "empty heights": (terrain(np.zeros((0, 4))), "z", wits.InputError),
    "all NaN": (terrain(np.full((4, 4), NAN)), "z", wits.TerrainError),
    "all nodata": (terrain(np.full((4, 4), -32767.0), nodata=-32767), "z", wits.TerrainError),
    "cell_size 0": (terrain(Z4, 0.0), "cell_size", wits.InputError),
    "cell_size NaN": (terrain(Z4, NAN), "cell_size", wits.InputError),
    "origin NaN": (terrain(Z4, origin=(NAN, 0.0)), "origin", wits.InputError),
    "origin of 3": (terrain(Z4, origin=(0, 0, 0)), "origin", wits.InputError),
}


@pytest.mark.parametrize("case", list(TERRAIN_CASES))
def test_terrain_from_array_refuses(case):
    fn, field, cls = TERRAIN_CASES[case]
    check(fn, field, cls)


@pytest.mark.parametrize("z, kw, field", [("abc", {}, "z"), ([[1.0, 2.0], [3.0]], {}, "z"),
                                          ([["1", "x"], ["3", "4"]], {}, "z"),
                                          (np.zeros((4, 4)), {"nodata": "none"}, "nodata")])
def test_terrain_from_array_refuses_non_numbers(z, kw, field):
    """Text or ragged heights leak numpy's bare ValueError instead of naming the field."""
    check(terrain(z, **kw), field, wits.InputError)


def test_terrain_heights_beyond_float32_are_not_silently_infinite():
    """The grid is float32: 1e39 becomes inf *after* the inf -> NaN replacement (and warns)."""
    z = np.zeros((4, 4))
    z[1, 2] = 1e39
    t = refused_or_answered(terrain(z), {"z"})
    assert t is None or not np.isinf(t.z).any(), t.z


# -- custom rover geometry -----------------------------------------------------------
def edited(key, path, value):
    cur = d = copy.deepcopy(wits.rovers.get(key).model_dump())
    for p in path[:-1]:
        cur = cur[p]
    cur[path[-1]] = value
    return d


GEOMETRY_CASES = [
    ("m2020", ("wheels", "front", "z"), 0.1, "wheels.front.z"),      # a wheel above its pivot
    ("m2020", ("wheels", "rear", "z"), 0.0, "wheels.rear.z"),
    ("osr", ("wheels", "front", "z"), 0.02, "wheels.front.z"),
    ("m2020", ("wheel_radius",), 0.0, "wheel_radius"),
    ("m2020", ("wheel_radius",), -0.26, "wheel_radius"),
    ("sojourner", ("wheel_radius",), NAN, "wheel_radius"),
    ("m2020", ("bogie_pivot", "x"), -2.0, "bogie_pivot.x"),           # behind the rear wheel
    ("m2020", ("bogie_pivot", "x"), -0.2, "bogie_pivot.x"),           # ahead of the middle wheel
    ("msl", ("bogie_pivot", "x"), -1.5, "bogie_pivot.x"),
    ("osr", ("bogie_pivot", "x"), 0.4, "bogie_pivot.x"),              # front_middle: beyond the front wheel
    ("m2020", ("bogie_pivot", "z"), -0.8, "bogie_pivot.z"),           # below its axles
    ("m2020", ("wheels", "middle", "y"), 0.0, "wheels.middle.y"),
    ("m2020", ("body", "z_bottom"), -0.95, "body.z_bottom"),          # belly under the ground (-0.893)
    ("m2020", ("bogie_carries",), "all", "bogie_carries"),
    ("m2020", ("key",), "", "key"),
]


@pytest.mark.parametrize("key, path, value, field", GEOMETRY_CASES)
@pytest.mark.parametrize("as_text", [False, True])
def test_invalid_custom_geometry_names_the_field(key, path, value, field, as_text):
    data = edited(key, path, value)
    if as_text:
        data = json.dumps(data)
    check(lambda: wits.rovers.from_json(data), field, wits.GeometryError)
    check(sim(rover=data), field, wits.GeometryError)  # simulate accepts a geometry dict / JSON too


@pytest.mark.parametrize("data", ["{not json", "[1, 2]", "null", 5])
def test_geometry_that_is_not_an_object(data):
    check(lambda: wits.rovers.from_json(data), "rover", wits.GeometryError)


@pytest.mark.parametrize("key", wits.rovers.names())
def test_presets_round_trip_through_json(key):
    g = wits.rovers.get(key)
    g.footprint()  # fills the cached derived arrays; equality must not depend on them
    back = wits.rovers.from_json(g.model_dump_json())
    assert back == g
    assert wits.rovers.from_json(g.model_dump()) == g
    np.testing.assert_array_equal(back.wheel_positions(), g.wheel_positions())
    assert back.footprint() == g.footprint()


def test_custom_geometry_round_trips_and_drives():
    g = wits.rovers.from_json(edited("m2020", ("key",), "m2020-narrow") | {"wheel_width": 0.3})
    assert wits.rovers.from_json(g.model_dump_json()) == g
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = wits.simulate(FLAT, g.model_dump_json(), WPS, [{"x": 10, "y": 12.5, "radius": 0.5}], step=0.5,
                          safe_distance=0.2, collision_distance=-0.1)   # negative collision distance is allowed
    assert np.isfinite(r.samples.pitch_deg).all() and g.footprint()[2] == pytest.approx(1.1845 + 0.15)
