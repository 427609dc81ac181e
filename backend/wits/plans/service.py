"""Plan operations: each validates, writes, bumps the revision and logs the change, in one transaction.

Routes call these; the caller commits. ``db`` is a storage session; SQL stays in ``wits.storage``.
"""
from __future__ import annotations

from ..errors import InputError, NotFoundError
from ..rovers import resolve
from ..storage import accounts as users
from ..storage import plans as store
from ..storage.models import utcnow
from ..terrain import Terrain
from .basis import Basis, advance, required, unchanged
from .inputs import rover_of
from .payloads import Member, MemberRemoved
from .presentation import hazard_json, plan_now, plan_out
from .schema import HazardIn, PlanCreate, PlanUpdate, WaypointsIn


def rover_field(rover) -> dict:
    """How a plan stores its rover: a preset key, or a validated custom geometry."""
    if isinstance(rover, str):
        resolve(rover)  # unknown keys fail here, naming the field
        return {"key": rover}
    return {"geometry": rover.model_dump()}


def _waypoints_now(plan) -> dict:
    return {"waypoints": plan.waypoints, "version": plan.waypoints_version}


def create_plan(db, data: PlanCreate, user):
    store.get_terrain(db, data.terrain_id)
    plan = store.add_plan(db, name=data.name, terrain_id=data.terrain_id, rover=rover_field(data.rover),
                          settings=data.settings.model_dump(), waypoints=[], created_by=user.id)
    store.log_event(db, plan, "plan_created", {"plan": plan_out(plan).model_dump(mode="json")}, user.username)
    return plan


def update_plan(db, plan, data: PlanUpdate, basis: Basis | None, user):
    """Change the name and rover (object ``plan``) and/or the settings (object ``settings``)."""
    if data.name is None and data.rover is None and data.settings is None:
        raise InputError("nothing to change: give name, rover or settings", field="body")
    rover = rover_field(data.rover) if data.rover is not None else None  # an unknown rover is a 422 first
    revision = advance(db, plan, required(basis), user.username)  # then the revision: it locks the plan row
    changes = {}
    if data.name is not None or rover is not None:
        unchanged(db, plan, basis, "plan", plan.version, lambda: plan_now(plan))
        plan.version = revision
    if data.settings is not None:
        unchanged(db, plan, basis, "settings", plan.settings_version, lambda: plan_now(plan))
        plan.settings_version = revision
    if data.name is not None:
        plan.name = changes["name"] = data.name
    if rover is not None:
        plan.rover = rover
        changes["rover"] = rover_of(plan) if isinstance(data.rover, str) else data.rover.key
        changes["rover_stored"] = rover  # the geometry too, for the history's replay (plans/history.py)
    if data.settings is not None:
        plan.settings = data.settings.model_dump()
        changes["settings"] = plan.settings
    return store.log_event(db, plan, "plan_updated", changes, user.username)


def check_on_terrain(terrain: Terrain, x: float, y: float, field: str | None = None) -> None:
    """``field`` names the list item; without one, the coordinate that is off (``x`` first) is the field."""
    x0, y0, x1, y1 = terrain.bounds
    if not (x0 <= x <= x1 and y0 <= y <= y1):
        field = field or ("x" if not x0 <= x <= x1 else "y")
        raise InputError(f"({x:g}, {y:g}) is outside the terrain ({x0:g}..{x1:g}, {y0:g}..{y1:g})", field=field)


def add_hazard(db, plan, terrain: Terrain, data: HazardIn, basis: Basis | None, user):
    """A new hazard needs no basis; a plan revision given is checked (the plan must still be at it)."""
    check_on_terrain(terrain, data.x, data.y)
    z = heights(terrain, [data.model_dump()])[0]
    revision = advance(db, plan, basis, user.username)  # first, like every write: the plan row is locked first
    hazard = store.add_hazard(db, plan, x=data.x, y=data.y, z=z, radius=data.radius, comment=data.comment,
                              source=data.source, author=user.username, version=revision)
    return hazard, store.log_event(db, plan, "hazard_added", {"hazard": hazard_json(hazard)}, user.username)


def add_hazards(db, plan, terrain: Terrain, hazards: list[dict], basis: Basis | None, user):
    """Add many checked hazards (``{x, y, z, radius, comment, source}``) in one revision: all, or none.

    Like adding one, it needs no basis; a plan revision given is checked before any insert."""
    for i, h in enumerate(hazards):
        check_on_terrain(terrain, h["x"], h["y"], f"hazards[{i}]")
    revision = advance(db, plan, basis, user.username)
    rows = [row | {"version": revision} for row in with_heights(terrain, hazards, user.username)]
    ids = store.add_hazards(db, plan, rows)
    added = set(ids)
    logged = [hazard_json(h) for h in plan.hazards if h.id in added]  # for the history
    event = store.log_event(db, plan, "hazards_imported", {"count": len(ids), "ids": ids, "hazards": logged},
                            user.username)
    return ids, event


def heights(terrain: Terrain, hazards: list[dict]) -> list[float | None]:
    """Each hazard's ``z``: its own, else the terrain height at its centre (None off the DEM or on nodata),
    the missing ones sampled in one call.

    Examples
    --------
    >>> flat = Terrain.from_array([[2.0, 2.0], [2.0, 2.0]], cell_size=1.0)
    >>> heights(flat, [{"x": 1.0, "y": 1.0}, {"x": 1.0, "y": 1.0, "z": 5.0}, {"x": 9.0, "y": 9.0, "z": None}])
    [2.0, 5.0, None]
    """
    missing = [i for i, h in enumerate(hazards) if h.get("z") is None]
    found = terrain.height([hazards[i]["x"] for i in missing], [hazards[i]["y"] for i in missing]).tolist()
    zs = [h.get("z") for h in hazards]
    for i, z in zip(missing, found):
        zs[i] = z if z == z else None  # NaN: nodata there
    return zs


def with_heights(terrain: Terrain, hazards: list[dict], author: str) -> list[dict]:
    """Hazard rows for storage, a missing ``z`` filled by :func:`heights`."""
    return [{k: h.get(k) for k in ("x", "y", "radius", "comment", "source")} | {"z": z, "author": author}
            for h, z in zip(hazards, heights(terrain, hazards))]


def update_hazard(db, plan, terrain: Terrain, hazard_id: int, data: HazardIn, basis: Basis | None, user):
    check_on_terrain(terrain, data.x, data.y)
    # The revision first: it locks the plan, so the hazard read next cannot change or vanish under a
    # concurrent write, and a stale plan revision is a 409 whatever happened to the hazard since.
    revision = advance(db, plan, required(basis), user.username)
    hazard = store.get_hazard(db, plan, hazard_id)
    unchanged(db, plan, basis, "hazard", hazard.version, lambda: hazard_json(hazard))
    hazard.version = revision
    hazard.x, hazard.y, hazard.radius, hazard.comment = data.x, data.y, data.radius, data.comment
    hazard.z = heights(terrain, [data.model_dump()])[0]
    hazard.updated_at = utcnow()
    return hazard, store.log_event(db, plan, "hazard_updated", {"hazard": hazard_json(hazard)}, user.username)


def delete_hazard(db, plan, hazard_id: int, basis: Basis | None, user):
    advance(db, plan, required(basis), user.username)  # first, as in update_hazard
    hazard = store.get_hazard(db, plan, hazard_id)
    unchanged(db, plan, basis, "hazard", hazard.version, lambda: hazard_json(hazard))
    store.delete_hazard(db, hazard)
    return store.log_event(db, plan, "hazard_deleted", {"hazard_id": hazard_id}, user.username)


def set_waypoints(db, plan, terrain: Terrain, data: WaypointsIn, basis: Basis | None, user):
    """Replace the waypoint list: one object, whose version is ``waypoints_version`` (docs/design.md §8.1)."""
    for i, w in enumerate(data.waypoints):
        check_on_terrain(terrain, w.x, w.y, f"waypoints[{i}]")
    revision = advance(db, plan, required(basis), user.username)  # first: it locks the plan row (see update_hazard)
    unchanged(db, plan, basis, "waypoints", plan.waypoints_version, lambda: _waypoints_now(plan))
    plan.waypoints_version = revision
    plan.waypoints = [w.model_dump() for w in data.waypoints]
    return store.log_event(db, plan, "waypoints_set", {"waypoints": plan.waypoints}, user.username)


def delete_plan(db, plan, basis: Basis | None) -> None:
    """Deleting changes everything: refused if anything changed after the basis (in either form)."""
    advance(db, plan, required(basis))  # a stale delete is refused like any write
    unchanged(db, plan, basis, "plan", plan.revision - 1, lambda: plan_now(plan))
    store.delete_plan(db, plan)


# -- roles granted on one plan, on top of each user's global role (/api/plans/{id}/members) --

def list_members(db, plan) -> list[Member]:
    """Every role granted on the plan.

    Examples
    --------
    >>> list_members(db, plan)                     # doctest: +SKIP
    [Member(username='ada', role='planner')]
    """
    return [Member(username=name, role=role) for name, role in store.members(db, plan.id)]


def set_member(db, plan, username: str, role: str) -> Member:
    """Give ``username`` the role viewer, scientist or planner on the plan."""
    store.set_member(db, plan.id, users.user_named(db, username).id, role)
    return Member(username=username, role=role)


def remove_member(db, plan, username: str) -> MemberRemoved:
    """Take back the role ``username`` has on the plan."""
    user = users.get_user(db, username)
    if user is None or not store.remove_member(db, plan.id, user.id):
        raise NotFoundError(f"{username!r} has no role on plan {plan.id}", field="username")
    return MemberRemoved(removed=username)
