from typing import Annotated

from urllib.parse import quote

from fastapi import APIRouter, Depends, Request, Response

from ...accounts.schema import (Account, AccountChange, IssuedToken, NewToken, PasswordChange, PasswordChanged,
                                Revoked, Token, TokenIn, User, UserIn)
from ...errors import NotFoundError
from ...storage import accounts as users
from ...storage import logins
from ...storage.models import User as UserRecord
from ..deps import SESSION_COOKIE, Attempt, CurrentUser, DbSession, Sessions, require
from ..resource_headers import LOCATED, located

router = APIRouter(tags=["accounts"])
Admin = Annotated[UserRecord, Depends(require("admin"))]


def _account(user) -> Account:
    return Account(username=user.username, role=user.role, disabled=user.disabled, created_at=user.created_at)


@router.get("/api/users")
def list_users(db: DbSession, _admin: Admin) -> list[Account]:
    """Every account, by name (admin)."""
    return [_account(u) for u in users.list_users(db)]


@router.get("/api/users/{username}")
def get_user(username: str, db: DbSession, _admin: Admin) -> Account:
    """One account (admin): 404 naming ``username`` if there is none."""
    return _account(users.user_named(db, username))


@router.patch("/api/users/{username}")
def change_user(username: str, data: AccountChange, db: DbSession, admin: Admin) -> Account:
    """Change an account's global role, disable or enable it, or set a new password (admin). Disabling it
    or a new password closes its browser sessions; a disabled account's API tokens are refused too.
    An admin cannot demote or disable their own account (403)."""
    return _account(users.change_account(db, admin, username, data.role, data.disabled, data.password))


@router.post("/api/me/password", responses={429: {
    "description": "too many failed logins or wrong current passwords for this user name or from this "
                   "address; the Retry-After header says when to try again"}})
def change_my_password(data: PasswordChange, db: DbSession, sessions: Sessions, user: CurrentUser,
                       request: Request, attempt: Attempt) -> PasswordChanged:
    """Change your own password (the current one is required: 422 naming ``current_password`` if wrong).
    Your browser sessions elsewhere are closed; this one stays. API tokens are not touched: revoke
    them under ``/api/me/tokens``. A wrong current password counts as a failed login, under the same
    limit (docs/security.md)."""
    closed = logins.change_password(db, sessions, user, data.current_password, data.new_password,
                                    request.cookies.get(SESSION_COOKIE), attempt.address, attempt.limits)
    return PasswordChanged(changed=True, sessions_closed=closed)


@router.post("/api/users", status_code=201, dependencies=[Depends(require("admin"))],
             responses={**LOCATED, 409: {"description": "a user of that name exists (code exists, field username)"}})
def create_user(data: UserIn, db: DbSession, response: Response) -> User:
    """A new account (admin): 201 with ``Location``, the account's URL."""
    user = users.create_user(db, data.username, data.password, data.role)
    located(response, f"/api/users/{quote(user.username, safe='')}")
    return User(username=user.username, role=user.role)


@router.post("/api/users/{username}/tokens", status_code=201, dependencies=[Depends(require("admin"))])
def issue_token_for(username: str, data: TokenIn, db: DbSession) -> IssuedToken:
    user = users.user_named(db, username)
    expires = data.expires_at()
    return IssuedToken(token=users.issue_token(db, user, data.name, expires_at=expires), username=username,
                       expires_at=expires)


@router.get("/api/me")
def me(user: CurrentUser) -> User:
    return User(username=user.username, role=user.role)


@router.get("/api/me/tokens")
def my_tokens(user: CurrentUser, db: DbSession) -> list[Token]:
    return [Token(id=t.id, name=t.name, prefix=t.prefix, created_at=t.created_at, expires_at=t.expires_at,
                  revoked=t.revoked_at is not None) for t in users.list_tokens(db, user)]


@router.post("/api/me/tokens", status_code=201)
def new_token(data: TokenIn, user: CurrentUser, db: DbSession) -> NewToken:
    """A new API token for scripts (``wits_`` and 40 base62 characters); the secret is shown this once
    and stored hashed. ``expires_in_days`` limits how long it works."""
    expires = data.expires_at()
    return NewToken(token=users.issue_token(db, user, data.name, expires_at=expires), expires_at=expires)


@router.delete("/api/me/tokens/{token_id}")
def revoke(token_id: int, user: CurrentUser, db: DbSession) -> Revoked:
    if not users.revoke_token(db, user, token_id):
        raise NotFoundError(f"no active token {token_id}", field="token_id")
    return Revoked(revoked=token_id)
