"""The next sol starts where the rover stopped: "Continue from here" makes a new plan at a drive's
executed end pose, and the campaign's traverse is every executed drive on a terrain."""
from __future__ import annotations

import numpy as np

from ..plans import service
from ..plans.schema import PlanCreate
from ..plans.presentation import hazard_json
from ..storage import drives as store
from ..storage import plans as plan_store
from ..telemetry.ipc import from_ipc
from .schema import ContinueIn, TraverseTrack
from .service import telemetry_of

MAX_TRACK_POINTS = 2000


def continue_from(db, plan, drive_id: int, data: ContinueIn, user):
    """A new plan on the same terrain with the same rover, settings and hazards, whose route starts at
    the drive's last position and whose ``start_heading_deg`` is its last heading (the first turn in
    place is checked from there). Returns the new plan record (its creation logged at revision 1)."""
    drive, tel = telemetry_of(db, plan, drive_id)
    end_x, end_y = float(tel["x"][-1]), float(tel["y"][-1])
    heading = float(tel["heading_deg"][-1]) % 360.0
    settings = {**plan.settings, "start_heading_deg": round(heading, 6)}
    rover = plan.rover.get("key") or plan.rover["geometry"]
    sol = f" (after sol {drive.sol})" if drive.sol is not None else ""
    name = data.name or f"{plan.name} — next{sol}"[:200]
    new = service.create_plan(db, PlanCreate(name=name, terrain_id=plan.terrain_id, rover=rover,
                                             settings=settings), user)
    rows = [{k: h[k] for k in ("x", "y", "z", "radius", "comment", "source")} | {"author": h["author"]}
            for h in (hazard_json(h) for h in plan.hazards)]
    if rows:
        plan_store.add_hazards(db, new, rows)
    new.waypoints = [{"x": round(end_x, 6), "y": round(end_y, 6)}]
    db.flush()
    db.refresh(new)
    # Revision 1 holds the hazards and the start: its event says so, for the history's replay, and
    # where it came from.
    created = plan_store.event_at(db, new.id, new.revision)
    created.payload = {**created.payload, "waypoints": new.waypoints,
                       "hazards": [hazard_json(h) for h in new.hazards],
                       "continued_from": {"plan_id": plan.id, "drive_id": drive.id, "sol": drive.sol}}
    db.flush()
    return new


def traverse(db, terrain_id: int) -> list[TraverseTrack]:
    """Every executed drive of every plan on the terrain, its track thinned to at most
    :data:`MAX_TRACK_POINTS` points (the first and last kept), oldest first."""
    tracks = []
    for record, owner in store.drives_on_terrain(db, terrain_id, with_columns=True):
        tel = from_ipc(record.columns)
        x, y = tel["x"], tel["y"]
        keep = np.unique(np.linspace(0, len(x) - 1, min(len(x), MAX_TRACK_POINTS)).astype(int))
        tracks.append(TraverseTrack(drive_id=record.id, plan_id=owner.id, plan_name=owner.name, name=record.name,
                                    sol=record.sol, x=np.round(x[keep], 4).tolist(), y=np.round(y[keep], 4).tolist()))
    return tracks
