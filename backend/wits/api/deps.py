"""Named dependencies: the database session, the current user, role checks, the plan, the revision."""
from __future__ import annotations

import re
from typing import Annotated

from fastapi import Depends, Header, Path, Request
from sqlalchemy.orm import Session

from ..accounts import at_least
from ..errors import AuthError, ForbiddenError, InputError
from ..storage import accounts as users
from ..storage import plans as store
from ..storage.models import PlanRecord, User


def get_db(request: Request):
    db = request.app.state.sessions()
    try:
        yield db
        db.commit()
    except BaseException:
        db.rollback()
        raise
    finally:
        db.close()
    event = getattr(request.state, "event", None)
    if event is not None:  # committed: wake this process's live subscribers of the plan
        request.app.state.wakeups.notify(event.plan_id)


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


def plan_access(needed: str):
    """A dependency giving the plan of the path, if the user's role on it carries ``needed``."""

    def check(db: DbSession, plan_id: Annotated[int, Path(ge=1)], user: CurrentUser) -> PlanRecord:
        plan = store.get_plan(db, plan_id)
        role = effective_role(db, plan, user)
        if not at_least(role, needed):
            raise ForbiddenError(f"this needs the {needed} role on plan {plan.id}; you are a {role}")
        return plan

    return check


PlanDep = Annotated[PlanRecord, Depends(plan_access("viewer"))]
ScientistPlan = Annotated[PlanRecord, Depends(plan_access("scientist"))]
PlannerPlan = Annotated[PlanRecord, Depends(plan_access("planner"))]


REVISION_TAG = r'^(W/)?"?([0-9]+)"?$'  # ASCII digits only: str.isdigit() also passes "²", which int() refuses


# Typed str, not str | None: a header is never null, and the documented schema should not say it may be.
def if_match(if_match: Annotated[str, Header(json_schema_extra={"pattern": REVISION_TAG})] = None) -> int | None:
    """The revision a write is based on, from ``If-Match: "<revision>"``."""
    if if_match is None:
        return None
    match = re.match(REVISION_TAG, if_match.strip())
    if match is None:
        raise InputError(f"If-Match must be a revision number, got {if_match!r}", field="If-Match")
    return int(match[2])


IfMatch = Annotated[int | None, Depends(if_match)]


def terrain_for(request: Request, db, terrain_id: int):
    """The :class:`~wits.Terrain` of a stored terrain record, from the app's terrain cache."""
    return request.app.state.terrains.get(store.get_terrain(db, terrain_id))


def based_on(header: int | None, body_revision: int | None) -> int | None:
    """The header wins; both given and different is a contradiction."""
    if header is not None and body_revision is not None and header != body_revision:
        raise InputError("If-Match and the body's revision disagree", field="revision")
    return header if header is not None else body_revision
