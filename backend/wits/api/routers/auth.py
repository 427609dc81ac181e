from fastapi import APIRouter, Request, Response

from ...accounts.schema import LoggedOut, LoginIn, Session
from ...storage import accounts as users
from ...storage import logins
from ..deps import SESSION_COOKIE, Attempt, CurrentUser, DbSession, Sessions

router = APIRouter(prefix="/api/auth", tags=["accounts"])


_LIMITED = {429: {"description": "too many failed logins for this user name or from this address; "
                                  "the Retry-After header says when to try again"}}


@router.post("/login", responses=_LIMITED)
def login(data: LoginIn, db: DbSession, sessions: Sessions, request: Request, response: Response,
          attempt: Attempt) -> Session:
    """Browser login: sets an HttpOnly, SameSite=Strict session cookie; returns the CSRF token.

    Failed logins are limited per user name and per client address (docs/security.md)."""
    user, secret, csrf = logins.log_in(db, sessions, data.username, data.password, attempt.address, attempt.limits)
    response.set_cookie(SESSION_COOKIE, secret, httponly=True, samesite="strict", path="/",
                        secure=request.url.scheme == "https", max_age=users.SESSION_HOURS * 3600)
    return Session(username=user.username, role=user.role, csrf_token=csrf)


@router.post("/logout")
def logout(request: Request, db: DbSession, response: Response) -> LoggedOut:
    cookie = request.cookies.get(SESSION_COOKIE)
    if cookie:
        users.close_session(db, cookie)
    response.delete_cookie(SESSION_COOKIE, path="/")
    return LoggedOut(logged_out=True)


@router.get("/session")
def session(user: CurrentUser, request: Request, db: DbSession) -> Session:
    """Who is logged in, and the session's CSRF token (for a reloaded page)."""
    cookie = request.cookies.get(SESSION_COOKIE)
    record = users.session_for(db, cookie) if cookie else None
    return Session(username=user.username, role=user.role, csrf_token=record.csrf_token if record else None)
