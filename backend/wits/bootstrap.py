"""First start: an admin account, and a default plan on the synthetic Mars terrain."""
from __future__ import annotations

from .accounts import new_secret
from .plans import service
from .plans.schema import PlanCreate
from .terrains.registration import create_synthetic_terrain
from .terrains.schema import SyntheticTerrainIn
from .storage import accounts as users
from .storage import plans as store


def first_start(sessions, bootstrap_token: str | None, announce=print, data_dir=None, demo_plan: bool = True) -> None:
    """On an empty database create the admin (password printed once) and, with ``demo_plan``, the default
    plan on a synthetic terrain (a mission's install, ``WITS_DEMO_PLAN=0``, starts with no plan and no
    terrain: its own come next).

    With ``data_dir`` the default terrain's tile files are prepared at once (it is small), so it is
    ready when the server answers; without, the background worker prepares it.

    With ``bootstrap_token`` set, it becomes the admin's API token, so scripts
    and tests can start a server and use it at once.
    """
    with sessions.begin() as db:
        if users.count_users(db) == 0:
            password = new_secret(12)
            admin = users.create_user(db, "admin", password, "admin")
            if bootstrap_token:
                users.issue_token(db, admin, "bootstrap", secret=bootstrap_token)
            announce(f"wits: created user 'admin' with password {password} (shown once; change it)")
        if demo_plan and not store.list_plans(db):
            admin = users.get_user(db, "admin")
            terrain = create_synthetic_terrain(db, SyntheticTerrainIn(name="Synthetic Mars terrain (seed 1)",
                                                                              seed=1), admin,
                                                       data_dir)
            service.create_plan(db, PlanCreate(name="First drive", terrain_id=terrain.id), admin)
