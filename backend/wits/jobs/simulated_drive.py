"""The ``drive`` job's work: the sent revision's command sequence driven by the simulated rover
(wits.physics, MuJoCo) on the plan's terrain, its telemetry stored as the plan's drive.

The revision is the one sent (jobs/drives.py), read from the plan's history, so that an edit made
after the send (the plan is a draft again) does not change what the rover was told. The drive is
stored at that revision, which makes the plan executed (plans/status.py ``mark_executed``).
"""
from __future__ import annotations

import numpy as np

from ..drives.service import store_drive
from ..physics import RoverModel, drive
from ..plans.history import at_revision
from ..plans.inputs import rover_of
from ..rovers import resolve
from ..plans.sequence import plan_sequence
from ..storage import plans as store
from ..storage.models import User
from ..telemetry import Telemetry

REACH_M = 5.0  # terrain kept around the route beyond its waypoints: the rover's own size and a drift


def run(ctx, params: dict) -> dict:
    """Simulate revision ``params["revision"]`` of plan ``params["plan_id"]``; progress 0.1 once the model
    is built, then the drive's own, 0.95 while it is stored. Returns ``{plan_id, revision, drive_id}``."""
    plan_id, revision = int(params["plan_id"]), int(params["revision"])
    with ctx.sessions() as db:
        plan = store.get_plan(db, plan_id)  # NotFoundError once deleted
        past = at_revision(db, plan, revision)
        record = store.get_terrain(db, plan.terrain_id)
        terrain = ctx.runner.plans.terrain_of(record)
        soil = (record.params or {}).get("soil_friction")
        sequence = plan_sequence(ctx.runner.plans, db, past)
        user = db.get(User, ctx.user_id) if ctx.user_id is not None else None
        author = user.username if user is not None else ""
    xs = [p.x for p in sequence.waypoints]
    ys = [p.y for p in sequence.waypoints]
    box = (min(xs) - REACH_M, min(ys) - REACH_M, max(xs) + REACH_M, max(ys) + REACH_M)
    kwargs = {} if soil is None else {"soil_friction": float(soil)}
    model = RoverModel(terrain, resolve(rover_of(past)), around=_on(terrain, box), **kwargs)
    ctx.progress(0.1)
    start = sequence.start
    columns = drive(model, start=(start.x, start.y, start.heading_deg), commands=sequence.primitives(),
                    rate_hz=10.0, progress=lambda f: ctx.progress(0.1 + 0.85 * f))
    ctx.progress(0.95)
    telemetry = Telemetry.from_columns(columns)
    with ctx.sessions.begin() as db:
        plan = store.get_plan(db, plan_id)
        record, _events = store_drive(db, plan, telemetry, name=f"simulated drive of revision {revision}",
                                      author=author, source="simulation", fmt="columns", revision=revision)
        drive_id = record.id
    ctx.progress(1.0)
    return {"plan_id": plan_id, "revision": revision, "drive_id": drive_id}


def _on(terrain, box):
    """The box clipped to the terrain (a route near its edge keeps what there is)."""
    x0, y0, x1, y1 = terrain.bounds
    return (float(np.clip(box[0], x0, x1)), float(np.clip(box[1], y0, y1)),
            float(np.clip(box[2], x0, x1)), float(np.clip(box[3], y0, y1)))
