"""Named dependencies: the database session, what its commit sets off (live notices, the job runner),
the current user, role checks, the plan, its terrain, the plan runner, the revision, and the parts of
the application a route uses (its settings and data directory, the image cache, the event socket's
services). Routes read ``app.state`` only through these."""
from __future__ import annotations

from pathlib import Path as FilePath
from typing import Annotated

from fastapi import Depends, Header, Path, Request, WebSocket
from sqlalchemy.orm import Session, sessionmaker

from ..accounts import at_least
from ..accounts.throttle import LoginLimits
from ..errors import AuthError, ForbiddenError, InputError
from ..plans.basis import TAG, Basis, combined
from ..plans.running import PlanRunner
from ..settings import Settings
from ..storage import accounts as users
from ..storage import read_snapshot
from ..storage.notify import changed_accounts
from ..storage import plans as store
from ..storage.models import PlanRecord, User
from ..terrain import Terrain
from .images import ImageCache
from .startup import Startup


class LiveNotices:
    """What a request sets off once its transaction has committed: the plans whose live subscribers it
    wakes, and the job runner when it queued a job.

    A route hands it the event its write logged (``notify.after_commit(event)``), or says it queued a
    job (``notify.job_queued()``); the database session dependency wakes the plan's sockets and the
    runner in this process only after a successful commit, so nobody is woken for a write that was
    rolled back, and no runner looks for a job before it is there.

    Examples
    --------
    >>> @router.put("/api/plans/{plan_id}/waypoints")                       # doctest: +SKIP
    ... def set_waypoints(plan: ScientistPlan, ..., notify: Notify) -> Change:
    ...     notify.after_commit(service.set_waypoints(db, plan, terrain, data, revision, user))
    """

    def __init__(self):
        self.plan_ids: list[int] = []
        self.jobs = False

    def after_commit(self, event) -> None:
        """Wake the subscribers of ``event.plan_id`` once the request's transaction commits."""
        self.plan_ids.append(event.plan_id)

    def job_queued(self) -> None:
        """Wake this process's job runner once the request's transaction (which stored the job) commits."""
        self.jobs = True


def live_notices() -> LiveNotices:
    return LiveNotices()


# One per request: the route and get_db share it (FastAPI caches a dependency within a request).
Notify = Annotated[LiveNotices, Depends(live_notices)]


READS = {"GET", "HEAD"}


def get_db(request: Request, notify: Notify):
    db = request.app.state.sessions()
    try:
        if request.method in READS:  # everything a read answers is of one moment (e.g. one plan revision)
            read_snapshot(db)
        yield db
        db.commit()
        accounts = changed_accounts(db)
    except BaseException:
        db.rollback()
        raise
    finally:
        db.close()
    for plan_id in notify.plan_ids:  # committed: wake this process's live subscribers of the plan
        request.app.state.plan_changed(plan_id)
    for user_id in accounts:  # committed: this process's sockets of the user check again (api/following.py)
        request.app.state.accounts.changed(user_id)
    if notify.jobs:  # committed: a job was queued (api/routers/jobs.py, terrains.py)
        request.app.state.jobs.kick()


# scope="function": commit before the response is sent, so a client never sees a write that may still fail.
DbSession = Annotated[Session, Depends(get_db, scope="function")]


SESSION_COOKIE = "wits_session"
SAFE_METHODS = {"GET", "HEAD", "OPTIONS"}


def current_user(request: Request, db: DbSession) -> User:
    """Scripts send ``Authorization: Bearer <token>``; browsers the session cookie plus, on
    every change, the ``X-CSRF-Token`` their login returned (a cookie alone never writes)."""
    auth = request.headers.get("authorization", "")
    scheme, _, secret = auth.partition(" ")
    if scheme.lower() == "bearer" and secret.strip():
        user = users.user_for_token(db, secret.strip())
        if user is None:
            raise AuthError("the token is unknown or revoked")
        return user
    cookie = request.cookies.get(SESSION_COOKIE)
    if cookie:
        session = users.session_for(db, cookie)
        if session is None:
            raise AuthError("the session has expired; log in again")
        if request.method not in SAFE_METHODS and request.headers.get("x-csrf-token") != session.csrf_token:
            raise ForbiddenError("missing or wrong X-CSRF-Token for a cookie session", field="X-CSRF-Token")
        return session.user
    raise AuthError("authentication required: log in, or send 'Authorization: Bearer <token>'")


CurrentUser = Annotated[User, Depends(current_user)]


class LoginAttempt:
    """Where a password attempt comes from and the limits it is counted under (docs/security.md)."""

    def __init__(self, request: Request):
        self.address = request.client.host if request.client else "unknown"
        self.limits = LoginLimits(window_s=request.app.state.settings.login_window_s)


Attempt = Annotated[LoginAttempt, Depends(LoginAttempt)]


def require(role: str):
    """A dependency that lets through users whose role carries ``role``'s rights."""

    def check(user: CurrentUser) -> User:
        if not at_least(user.role, role):
            raise ForbiddenError(f"this needs the {role} role; you are a {user.role}")
        return user

    return check


Viewer = Annotated[User, Depends(require("viewer"))]
Planner = Annotated[User, Depends(require("planner"))]


def effective_role(db, plan: PlanRecord, user: User) -> str:
    """The higher of the user's global role and their role on this plan."""
    granted = store.member_role(db, plan.id, user.id)
    return granted if granted and not at_least(user.role, granted) else user.role


def load_plan(db: DbSession, plan_id: Annotated[int, Path(ge=1)]) -> PlanRecord:
    """The plan of the path, unchecked: only through :func:`plan_access` (once per request, cached)."""
    return store.get_plan(db, plan_id)


def plan_access(needed: str):
    """A dependency giving the plan of the path, if the user's role on it carries ``needed``."""

    # The user first: no credentials is a 401 before an unknown plan is a 404.
    def check(db: DbSession, user: CurrentUser, plan: Annotated[PlanRecord, Depends(load_plan)]) -> PlanRecord:
        if at_least(user.role, needed):  # a grant can only raise a role: no need to look one up
            return plan
        role = effective_role(db, plan, user)
        if not at_least(role, needed):
            raise ForbiddenError(f"this needs the {needed} role on plan {plan.id}; you are a {role}")
        return plan

    return check


PlanDep = Annotated[PlanRecord, Depends(plan_access("viewer"))]
ScientistPlan = Annotated[PlanRecord, Depends(plan_access("scientist"))]
PlannerPlan = Annotated[PlanRecord, Depends(plan_access("planner"))]


# Typed str, not str | None: a header is never null, and the documented schema should not say it may be.
def if_match(if_match: Annotated[str, Header(json_schema_extra={"pattern": TAG})] = None) -> Basis | None:
    """What a write is based on, from ``If-Match``: ``"v<version>"`` or the plan revision ``"<revision>"``."""
    return None if if_match is None else Basis.parse(if_match)


IfMatch = Annotated[Basis | None, Depends(if_match)]


def plan_runner(request: Request) -> PlanRunner:
    """The application's :class:`~wits.plans.running.PlanRunner` (terrain and simulation caches)."""
    return request.app.state.runner


Runner = Annotated[PlanRunner, Depends(plan_runner)]


def plan_terrain(plan: Annotated[PlanRecord, Depends(load_plan)], db: DbSession, runner: Runner) -> Terrain:
    """The :class:`~wits.Terrain` the plan of the path stands on.

    Declare it after the plan's access dependency (``ScientistPlan``, ...): dependencies are solved
    in order, so a refused caller is refused before the terrain is loaded.
    """
    return runner.terrain(db, plan.terrain_id)


PlanTerrain = Annotated[Terrain, Depends(plan_terrain)]


def based_on(header: Basis | None, body_revision: int | None) -> Basis | None:
    """The header wins; both given and naming different numbers is a contradiction."""
    return combined(header, body_revision)


def app_settings(request: Request) -> Settings:
    """The settings the application was made with (``create_app``)."""
    return request.app.state.settings


AppSettings = Annotated[Settings, Depends(app_settings)]


def data_dir(settings: AppSettings) -> FilePath:
    """The data directory: uploads, prepared tiles, caches (``WITS_DATA_DIR``)."""
    return settings.data_dir


DataDir = Annotated[FilePath, Depends(data_dir)]


def session_maker(request: Request) -> sessionmaker:
    """The maker of database sessions, for work that must commit apart from the request's own (a login's
    failure count survives the request's rollback)."""
    return request.app.state.sessions


Sessions = Annotated[sessionmaker, Depends(session_maker)]


def image_cache(request: Request) -> ImageCache:
    """The encoded overhead images of this process (api/images.py)."""
    return request.app.state.images


Images = Annotated[ImageCache, Depends(image_cache)]


class LiveServices:
    """What a plan's event socket uses of the application: sessions, whether PostgreSQL's NOTIFY wakes
    it (else it polls more often), the accounts it follows, its wakeups, the presence and the feeds."""

    def __init__(self, state):
        self.sessions = state.sessions
        self.notified = state.engine.dialect.name == "postgresql"
        self.accounts, self.wakeups = state.accounts, state.wakeups
        self.presence, self.feeds = state.presence, state.feeds


def live_services(websocket: WebSocket) -> LiveServices:
    return LiveServices(websocket.app.state)


Live = Annotated[LiveServices, Depends(live_services)]


def startup_of(request: Request) -> Startup:
    """The loading of the solvers at the start (``/api/health`` says ``starting`` until it is done)."""
    return request.app.state.startup


Starting = Annotated[Startup, Depends(startup_of)]
