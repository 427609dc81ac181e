"""The plain C loop of ``make bench`` (wits.rover.c_loop) and the numba small-angle kernel agree.

Correctness only, no timing: on the Gale crater DEM, poses spread over the whole raster (edges,
off-terrain and unreachable poses included) and along a path, for a rover of each linkage kind,
the two fill the same arrays to 1e-9 and raise the same flags.
"""
import shutil

import numpy as np
import pytest

import wits
from wits.rover.c_loop import compile_c_loop
from wits.rover.linkage import pack
from wits.rover.poses import kernel_args
from wits.rover.small_angle import solve_small_angle

from shared import GALE, need

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (cc) on PATH")


@pytest.fixture(scope="module")
def gale():
    return wits.Terrain.open(need(GALE / "gale_dem_1m.tif"))


@pytest.fixture(scope="module")
def c_loop(tmp_path_factory):
    return compile_c_loop(tmp_path_factory.mktemp("c_loop"))


def both(terrain, rover, x, y, heading_deg, c_loop):
    """Outputs (out, wheel_z, flags) of the numba kernel and of the C loop on the same inputs."""
    args = kernel_args(terrain, rover, pack(rover), x, y, np.radians(heading_deg))
    n = x.size
    runs = []
    for fn in (solve_small_angle, c_loop):
        outs = (np.full((9, n), -1.0), np.full((n, 6), -1.0), np.full(n, 255, np.uint8))
        fn(*args, *outs)
        runs.append(outs)
    return runs


def assert_same(runs):
    (out_a, wz_a, fl_a), (out_b, wz_b, fl_b) = runs
    assert np.array_equal(fl_a, fl_b)
    for a, b in ((out_a, out_b), (wz_a, wz_b)):
        assert np.array_equal(np.isnan(a), np.isnan(b))
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9, equal_nan=True)


@pytest.mark.parametrize("key", ["m2020", "osr"])
def test_c_loop_equals_the_kernel_over_the_whole_gale_dem(gale, c_loop, key):
    rover = wits.rovers.get(key)
    rng = np.random.default_rng(24)
    x_min, y_min, x_max, y_max = gale.bounds
    n = 20_000
    pad = 5.0  # some poses hang over the edge or lie off the terrain
    x = rng.uniform(x_min - pad, x_max + pad, n)
    y = rng.uniform(y_min - pad, y_max + pad, n)
    h = rng.uniform(0.0, 360.0, n)
    runs = both(gale, rover, x, y, h, c_loop)
    assert_same(runs)
    flags = runs[0][2]
    assert (flags == 0).any() and (flags & wits.PoseFlag.OFF_TERRAIN).any()
    assert np.isfinite(runs[0][0][7]).sum() > n // 2  # clearances were read, not all skipped


def test_c_loop_equals_the_kernel_along_a_path(gale, c_loop):
    rover = wits.rovers.get("m2020")
    x_min, y_min, x_max, y_max = gale.bounds
    t = np.linspace(0.0, 1.0, 5_000)
    x = x_min + (x_max - x_min) * (0.1 + 0.8 * t)
    y = y_min + (y_max - y_min) * (0.5 + 0.3 * np.sin(6 * t))
    h = np.repeat(np.linspace(10.0, 350.0, 50), t.size // 50)  # constant per leg, as on a path
    assert_same(both(gale, rover, x, y, h, c_loop))


def test_the_kernel_equals_solve_poses(gale):
    """The kernel the bench times is the one ``solve_poses`` runs."""
    rover = wits.rovers.get("m2020")
    cx, cy = (gale.bounds[0] + gale.bounds[2]) / 2, (gale.bounds[1] + gale.bounds[3]) / 2
    x, y = cx + np.arange(200.0), np.full(200, cy)
    p = wits.solve_poses(gale, rover, x, y, 45.0, mode="small_angle")
    args = kernel_args(gale, rover, pack(rover), x, y, np.radians(np.full(200, 45.0)))
    out, wz, fl = np.empty((9, 200)), np.empty((200, 6)), np.zeros(200, np.uint8)
    solve_small_angle(*args, out, wz, fl)
    np.testing.assert_array_equal(out[1], p.pitch_deg)
    np.testing.assert_array_equal(out[7], p.clearance_m)
    np.testing.assert_array_equal(fl, p.flags)
