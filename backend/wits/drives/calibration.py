"""Slip, calibrated (docs/telemetry.md "Slip"): the slip model of a rover on a terrain, fitted from every
drive stored on it, and the plan's predicted positions at its waypoints with their ellipses.

A drive's slip is measured against what its wheels commanded (their rates, else the speed of the
sequence it executed) on the slope along its heading (the terrain's, over the wheelbase); the
prediction uses the same slope at the plan's samples, so the two see the same ground.
"""
from __future__ import annotations

import json
from typing import NamedTuple

import numpy as np

from ..plans.inputs import rover_of
from ..plans.running import ResultCache
from ..rovers import resolve
from ..slip import (DEFAULT_GROWTH, NO_SLIP, SlipModel, binned, commanded_speed, fit_slip,
                    growth_from_residuals, measured_slip, predict_waypoints, slope_along)
from ..storage import drives as store
from ..storage.plans import get_terrain
from ..telemetry.ipc import from_ipc
from .comparison import planned_parts, schedule_of
from .schema import Prediction, SlipCoefficients, SlipFit, WaypointPrediction

MAX_POINTS = 20_000  # measurements the fit keeps per drive (10 Hz over half an hour)
# Fits made, keyed by everything they are made of (below): a plan's prediction and the slip plot are
# asked for by everyone on the plan at every revision, and a fit reads every drive's telemetry.
_FITS = ResultCache(16)


def rover_key(plan) -> str:
    rover = rover_of(plan)
    return rover if isinstance(rover, str) else str(rover.get("key", "custom"))


def _wheelbase(geometry) -> float:
    w = geometry.wheel_positions()
    return float(w[:, 0].max() - w[:, 0].min())


def _measurements(terrain, geometry, tel, sequence):
    """(slope_deg, slip) of one drive's straight driving."""
    cols = tel.columns(only_present=True)
    speed = commanded_speed(cols, geometry.wheel_radius)
    if speed is None:  # no wheel rates: the sequence's schedule says when it drove, and how fast
        s, _ = schedule_of(sequence).at(cols["t_s"])
        speed = np.gradient(s, cols["t_s"])
        speed = np.where(speed > 1e-4, sequence.drive_speed_mps, 0.0)
    slope = slope_along(terrain, cols["x"], cols["y"], cols["heading_deg"], _wheelbase(geometry))
    slip = measured_slip(cols["t_s"], cols["x"], cols["y"], cols["heading_deg"], speed)  # on the horizontal
    keep = np.flatnonzero(np.isfinite(slip) & np.isfinite(slope))
    if len(keep) > MAX_POINTS:
        keep = keep[np.linspace(0, len(keep) - 1, MAX_POINTS).astype(int)]
    return slope[keep], slip[keep]


class Calibration(NamedTuple):
    """A fitted slip model, its error growth (along, cross; m² per m), the :class:`SlipFit` answer, and
    whether it was made before this request asked."""

    model: SlipModel
    growth: tuple[float, float]
    fit: SlipFit
    cached: bool


def fit_for(db, runner, plan) -> Calibration:
    """The slip model of ``plan``'s rover on its terrain, from every drive of every plan there with that
    rover; its error growth from the drives' final errors once corrected by the model.

    Made once for a set of drives: a new drive of this rover (or one gone, or a plan's rover changed
    to or from it) fits anew."""
    terrain = get_terrain(db, plan.terrain_id)
    key = rover_key(plan)
    # what the fit is made of, read without the telemetry; only this rover's drives' is read to fit
    drives = tuple((d.id, d.created_at) for d, owner in store.drives_on_terrain(db, plan.terrain_id)
                   if rover_key(owner) == key)
    made_of = (terrain.id, terrain.created_at, json.dumps(rover_of(plan), sort_keys=True), drives)
    cached = _FITS.has(made_of)
    return Calibration(*_FITS.get_or_make(made_of, lambda: _fit(db, runner, plan, [d for d, _ in drives])),
                       cached=cached)


def _fit(db, runner, plan, drive_ids) -> tuple[SlipModel, tuple[float, float], SlipFit]:
    key = rover_key(plan)
    geometry = resolve(rover_of(plan))
    terrain = runner.terrain(db, plan.terrain_id)
    used = []
    slopes, slips = [], []
    for record, owner in store.drives_on_terrain(db, plan.terrain_id, with_columns=True, ids=drive_ids):
        tel = from_ipc(record.columns)
        try:
            _past, samples, sequence = planned_parts(db, runner, owner, record.plan_revision)
        except Exception:  # noqa: BLE001 - a drive whose plan revision has no route is no measurement
            continue
        t, s = _measurements(terrain, geometry, tel, sequence)
        slopes.append(t), slips.append(s)
        used.append((tel, samples, sequence))
    theta = np.concatenate(slopes) if slopes else np.zeros(0)
    slip = np.concatenate(slips) if slips else np.zeros(0)
    fitted = len(theta) >= 20
    model = fit_slip(theta, slip) if fitted else NO_SLIP
    growth = _growth(model, used, terrain, geometry) if fitted else DEFAULT_GROWTH
    lo, hi = (float(theta.min()), float(theta.max())) if len(theta) else (0.0, 0.0)
    grid = np.linspace(lo, hi, 41) if hi > lo else np.array([lo])
    answer = SlipFit(terrain_id=plan.terrain_id, rover=key, drives=len(used), fitted=fitted,
                     model=SlipCoefficients(**model.as_dict()), binned=binned(theta, slip),
                     curve={"slope_deg": grid.round(3).tolist(), "slip": model.slip(grid).round(5).tolist()},
                     growth_along_m2_per_m=growth[0], growth_cross_m2_per_m=growth[1])
    return model, growth, answer


def _slopes_of(terrain, geometry, samples) -> dict:
    """The plan's samples with ``pitch_deg`` replaced by the terrain's slope along the heading (what the
    fit measured slip against)."""
    slope = slope_along(terrain, samples["x"], samples["y"], samples["heading_deg"], _wheelbase(geometry))
    return {**samples, "pitch_deg": np.nan_to_num(slope)}


def _waypoint_s(sequence) -> list[float]:
    s = [0.0]
    for c in sequence.commands:
        if c.kind == "drive":
            s.append(s[-1] + c.distance_m)
    return s


def _growth(model, used, terrain, geometry):
    """Error growth from the drives' final errors against the slip-corrected prediction of their end."""
    along, cross, dist = [], [], []
    for tel, samples, sequence in used:
        predicted = predict_waypoints(_waypoint_s(sequence), _slopes_of(terrain, geometry, samples), model)[-1]
        end_heading = np.radians(sequence.commands[-1].end.heading_deg)
        dx = tel["x"][-1] - predicted["predicted"]["x"]
        dy = tel["y"][-1] - predicted["predicted"]["y"]
        along.append(dx * np.sin(end_heading) + dy * np.cos(end_heading))
        cross.append(-dx * np.cos(end_heading) + dy * np.sin(end_heading))
        dist.append(sequence.totals.distance_m)
    return growth_from_residuals(along, cross, dist)


def prediction_for(db, runner, plan) -> tuple[Prediction, bool]:
    """The plan's waypoints as the slip model expects the rover to reach them (its current revision), and
    whether the fit was made before."""
    model, growth, fit, cached = fit_for(db, runner, plan)
    _past, samples, sequence = planned_parts(db, runner, plan, plan.revision)
    geometry = resolve(rover_of(plan))
    terrain = runner.terrain(db, plan.terrain_id)
    points = predict_waypoints(_waypoint_s(sequence), _slopes_of(terrain, geometry, samples), model, growth)
    return Prediction(plan_id=plan.id, revision=plan.revision, slip=fit,
                      waypoints=[WaypointPrediction(**p) for p in points]), cached
