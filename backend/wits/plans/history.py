"""A plan's history from its event log (docs/design.md §8.1 "History"): the changes (who, what, when,
revision), the plan as it was at any revision (the log replayed), and restoring one as a new revision.

The log holds every change with what it wrote, so a past revision is the replay of the events up to
it. Only imports logged before the log carried their hazards name them by id: such a revision is
rebuilt from the stored rows while they are unchanged since, and refused (404) otherwise.
"""
from __future__ import annotations

from datetime import datetime
from types import SimpleNamespace

from pydantic import BaseModel, Field

from ..errors import InputError, NotFoundError
from ..storage import plans as store
from ..storage.models import utcnow
from .basis import Basis, advance, required, unchanged
from .presentation import hazard_json, plan_now, plan_out
from .service import check_on_terrain


class HistoryEntry(BaseModel):
    """One change to a plan, as the History panel lists it."""

    revision: int
    kind: str
    author: str | None
    created_at: datetime
    summary: str = Field(description="what changed, in words (e.g. 'moved hazard 12 \"boulder\"')")


def _hazard_words(h: dict) -> str:
    return f"hazard {h['id']}" + (f" “{h['comment']}”" if h.get("comment") else "")


def summary(kind: str, payload: dict) -> str:
    """What an event changed, in words.

    Examples
    --------
    >>> summary("waypoints_set", {"waypoints": [{"x": 1, "y": 2}, {"x": 3, "y": 4}]})
    'set 2 waypoints'
    >>> summary("plan_updated", {"settings": {}, "name": "b"})
    'changed the name, settings'
    """
    if kind == "plan_created":
        return "created the plan"
    if kind in ("hazard_added", "hazard_updated"):
        return ("added " if kind == "hazard_added" else "changed ") + _hazard_words(payload["hazard"])
    if kind == "hazard_deleted":
        return f"deleted hazard {payload.get('hazard_id')}"
    if kind == "hazards_imported":
        return f"imported {payload.get('count', 0)} hazards"
    if kind == "waypoints_set":
        return f"set {len(payload.get('waypoints') or [])} waypoints"
    if kind == "plan_updated":
        return "changed the " + ", ".join(k for k in ("name", "rover", "settings") if k in payload)
    if kind == "plan_restored":
        return f"restored revision {payload.get('from_revision')}"
    if kind == store.STATUS_EVENT:
        return status_summary(payload)
    return kind


def status_summary(payload: dict) -> str:
    """What a ``plan_status`` event (plans/status.py) did, in words.

    Examples
    --------
    >>> status_summary({"change": "approved", "status": {"approved_revision": 12}})
    'approved revision 12'
    >>> status_summary({"change": "edited", "was": "approved", "approved_revision": 12})
    'back to draft: revision 12 was approved, this change needs a new approval'
    """
    change, status = payload.get("change"), payload.get("status") or {}
    if change == "approved":
        return f"approved revision {status.get('approved_revision')}"
    if change == "withdrawn":
        return f"withdrew the approval of revision {payload.get('approved_revision')}"
    if change == "sent":
        return f"sent revision {status.get('sent_revision')} to the rover (job {payload.get('job_id')})"
    if change == "executed":
        return f"revision {payload.get('revision')} executed: its drive's telemetry is stored"
    if change == "edited":
        approved = payload.get("approved_revision")
        what = f"revision {approved} was {payload.get('was')}" if approved else f"the plan was {payload.get('was')}"
        return f"back to draft: {what}, this change needs a new approval"
    return f"status {status.get('status')}"


def entries(db, plan, before: int | None = None, limit: int = 200) -> list[HistoryEntry]:
    """The plan's changes, newest first: at most ``limit``, older than revision ``before`` if given."""
    return [HistoryEntry(revision=e.revision, kind=e.kind, author=e.author, created_at=e.created_at,
                         summary=summary(e.kind, e.payload)) for e in store.events_before(db, plan.id, before, limit)]


def _stored_rover(rover) -> dict:
    return {"geometry": rover} if isinstance(rover, dict) else {"key": rover}


def at_revision(db, plan, revision: int):
    """The plan as it was at ``revision``: an object with a plan record's attributes (and its hazards'),
    which :class:`~wits.plans.running.PlanRunner` simulates and answers like the plan itself."""
    if not 1 <= revision <= plan.revision:
        raise NotFoundError(f"plan {plan.id} has no revision {revision} (it is at {plan.revision})", field="revision")
    past = SimpleNamespace(id=plan.id, terrain_id=plan.terrain_id, created_at=plan.created_at, revision=revision,
                           name=plan.name, rover=plan.rover, settings=plan.settings, waypoints=[], version=1,
                           settings_version=1, waypoints_version=1, updated_at=plan.created_at)
    hazards: dict[int, dict] = {}
    for e in store.events_up_to(db, plan.id, revision):
        if e.kind in store.NO_REVISION_EVENTS:  # a status, a drive: no change of the plan's content (nor of when)
            continue
        p, r = e.payload, e.revision
        past.updated_at = e.created_at
        if e.kind in ("plan_created", "plan_restored"):
            before = p["plan"]
            past.name, past.rover, past.settings = before["name"], _stored_rover(before["rover"]), before["settings"]
            past.version = past.settings_version = past.waypoints_version = r
            if "hazards" in p:  # a restore, or a plan made from a plan file
                hazards = {h["id"]: h for h in p["hazards"]}
            past.waypoints = p.get("waypoints", past.waypoints)
        elif e.kind == "plan_updated":
            if "name" in p or "rover" in p:
                past.name = p.get("name", past.name)
                if "rover_stored" in p:
                    past.rover = p["rover_stored"]
                elif "rover" in p:
                    past.rover = {"key": p["rover"]}
                past.version = r
            if "settings" in p:
                past.settings, past.settings_version = p["settings"], r
        elif e.kind in ("hazard_added", "hazard_updated"):
            hazards[p["hazard"]["id"]] = p["hazard"]
        elif e.kind == "hazard_deleted":
            hazards.pop(p["hazard_id"], None)
        elif e.kind == "hazards_imported":
            for h in p.get("hazards") or _imported_rows(db, plan, p.get("ids") or [], r):
                hazards[h["id"]] = h
        elif e.kind == "waypoints_set":
            past.waypoints, past.waypoints_version = p["waypoints"], r
    past.hazards = [_hazard(h) for _, h in sorted(hazards.items())]
    return past


def _imported_rows(db, plan, ids: list[int], revision: int) -> list[dict]:
    """Hazards an old import named by id only, from their rows: only while unchanged since that import."""

    rows = {h.id: h for h in plan.hazards}
    if any(i not in rows or rows[i].version != revision for i in ids):
        raise NotFoundError(f"revision {revision} cannot be rebuilt: the hazards it imported were logged by id "
                            "and have changed since", field="revision")
    return [hazard_json(rows[i]) for i in ids]


def _hazard(h: dict):
    fields = {k: h.get(k) for k in ("id", "x", "y", "z", "radius", "comment", "source", "author", "version")}
    stamp = lambda k: datetime.fromisoformat(h[k]) if isinstance(h.get(k), str) else (h.get(k) or utcnow())  # noqa: E731
    return SimpleNamespace(**fields, created_at=stamp("created_at"), updated_at=stamp("updated_at"))


def restore(db, plan, terrain, revision: int, basis: Basis | None, user):
    """Make the plan what it was at ``revision``, as one new revision (a planner's; refused if anything
    changed after the basis, like a deletion). Hazards still there keep their ids; deleted ones come
    back with new ids."""
    if revision >= plan.revision:
        raise InputError(f"revision {revision} is not a past revision of plan {plan.id} (it is at {plan.revision})",
                         field="from_revision")
    past = at_revision(db, plan, revision)
    for h in past.hazards:
        check_on_terrain(terrain, h.x, h.y, "revision")
    new = advance(db, plan, required(basis), user.username)
    unchanged(db, plan, basis, "plan", plan.revision - 1, lambda: plan_now(plan))
    if (plan.name, plan.rover) != (past.name, past.rover):
        plan.name, plan.rover, plan.version = past.name, past.rover, new
    if plan.settings != past.settings:
        plan.settings, plan.settings_version = past.settings, new
    if plan.waypoints != past.waypoints:
        plan.waypoints, plan.waypoints_version = past.waypoints, new
    now = {h.id: h for h in plan.hazards}
    wanted = {h.id for h in past.hazards}
    for h in [h for i, h in now.items() if i not in wanted]:
        store.delete_hazard(db, h)
    for h in past.hazards:
        fields = {"x": h.x, "y": h.y, "z": h.z, "radius": h.radius, "comment": h.comment, "source": h.source}
        current = now.get(h.id)
        if current is None:
            store.add_hazard(db, plan, **fields, author=h.author or user.username, version=new)
        elif any(getattr(current, k) != v for k, v in fields.items()):
            for k, v in fields.items():
                setattr(current, k, v)
            current.version, current.updated_at = new, utcnow()
    db.flush()
    db.expire(plan, ["hazards"])
    payload = {"from_revision": revision, "plan": plan_out(plan).model_dump(mode="json"),
               "hazards": [hazard_json(h) for h in plan.hazards], "waypoints": plan.waypoints}
    payload["plan"]["rover"] = plan.rover.get("geometry") or plan.rover.get("key")
    return store.log_event(db, plan, "plan_restored", payload, user.username)

