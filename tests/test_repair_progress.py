"""A route repair reports progress through every stretch of its work (issue 24 §1): a job's cancel
lands at a progress call, so no stretch may run long without one. The last stretch of an exact
repair at a 0.02 m step (shortening and tightening the found path, leg checks at the plan's step)
once ran 13-16 s with none.

The gap is measured in poses solved between two progress calls, counted at the solver itself (the
real solver, wrapped to count its poses), so the bound does not depend on the machine's speed; a
loose bound on the wall-clock gap beside it.
"""
import time

import numpy as np
import pytest
from scipy.ndimage import gaussian_filter

import wits
import wits.route.blocked
import wits.route.legs
import wits.traverse.drive
import wits.traverse.turns
from wits.route.legs import TICK_POSES

STEP = 0.02
LENGTH = 90.0  # metres of one leg: the whole drive is the last leg


@pytest.fixture(scope="module")
def rough():
    """Rolling ground (0.1 m cells, a few decimetres of relief), so the exact solver has work at every pose."""
    rng = np.random.default_rng(3)
    z = gaussian_filter(rng.normal(0.0, 1.0, (400, 1400)), 4) * 1.5
    return wits.Terrain.from_array(z.astype(np.float32), cell_size=0.1)


@pytest.fixture
def counted(monkeypatch):
    """The poses solved so far, by every module of the repair that solves poses."""
    solved = [0]
    real = wits.rover.poses.solve_poses

    def counting(terrain, geometry, x, y, heading_deg, *args, **kwargs):
        solved[0] += int(np.size(x))
        return real(terrain, geometry, x, y, heading_deg, *args, **kwargs)

    for module in (wits.route.legs, wits.route.blocked, wits.traverse.drive, wits.traverse.turns):
        monkeypatch.setattr(module, "solve_poses", counting)
    return solved


def test_an_exact_repair_at_a_fine_step_reports_progress_at_least_every_batch_of_poses(rough, counted):
    y = 20.0
    rocks = [wits.Hazard(x=float(x), y=y + (1.2 if i % 2 else -1.2), radius=1.0, comment="rock")
             for i, x in enumerate(np.arange(15.0, LENGTH - 5, 9.0))]
    calls = []  # (wall clock, poses solved so far, fraction)
    start = (time.perf_counter(), counted[0], None)
    fix = wits.repair_route(rough, "m2020", [(5.0, y), (5.0 + LENGTH, y)], rocks, step=STEP, mode="exact",
                            progress=lambda f: calls.append((time.perf_counter(), counted[0], f)))
    end = (time.perf_counter(), counted[0], None)
    assert fix.ok, fix.message
    assert len(fix.waypoints) > 2  # a detour round the rocks, so the last stretch had corners to work on
    fractions = [f for _, _, f in calls]
    assert fractions == sorted(fractions) and 0 < fractions[0] and fractions[-1] < 1
    marks = [start, *calls, end]
    poses = [b[1] - a[1] for a, b in zip(marks, marks[1:])]
    wall = [b[0] - a[0] for a, b in zip(marks, marks[1:])]
    assert counted[0] > 10 * TICK_POSES  # enough work that the bound means something
    # At most one batch between two calls, beside the final simulation of the path (its poses at the
    # step, and the turns': 90 m / 0.02 m = 4500 samples) after the last one.
    assert max(poses[:-1]) <= TICK_POSES, max(poses[:-1])
    assert poses[-1] <= 2 * LENGTH / STEP + 5000, poses[-1]
    # Loose, for a machine with other work on it: a batch of exact poses is ~0.3 s on one free core.
    assert max(wall) < 5.0, max(wall)


def test_a_cancel_raised_at_a_progress_call_ends_the_repair_early_in_its_last_stretch(rough, counted):
    """What progress raises ends the repair where it is: a cancel asked for as the last leg is found
    lands within one batch of poses of the last stretch, not after it."""
    y = 20.0
    rocks = [wits.Hazard(x=float(x), y=y + (1.2 if i % 2 else -1.2), radius=1.0, comment="rock")
             for i, x in enumerate(np.arange(15.0, LENGTH - 5, 9.0))]
    asked = []  # poses solved when the cancel was asked for

    class Cancelled(Exception):
        pass

    def cancel_once_the_legs_are_found(fraction):
        if asked:
            raise Cancelled
        if fraction >= 0.85 - 1e-9:  # every leg found (docs: 0.05 + 0.8 for the legs)
            asked.append(counted[0])

    with pytest.raises(Cancelled):
        wits.repair_route(rough, "m2020", [(5.0, y), (5.0 + LENGTH, y)], rocks, step=STEP, mode="exact",
                          progress=cancel_once_the_legs_are_found)
    assert counted[0] - asked[0] <= TICK_POSES, counted[0] - asked[0]
