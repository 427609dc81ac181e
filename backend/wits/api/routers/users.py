from typing import Literal

from fastapi import APIRouter, Depends
from pydantic import BaseModel, ConfigDict, Field

from ...errors import InputError, NotFoundError
from ...plans.schema import NO_NUL
from ...storage import accounts as users
from ..deps import CurrentUser, DbSession, require

router = APIRouter(tags=["accounts"])


class UserIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    username: str = Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_.@-]+$")
    password: str = Field(min_length=10, max_length=200)
    role: Literal["viewer", "scientist", "planner", "admin"]


class UserOut(BaseModel):
    username: str
    role: str


class TokenIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field("", max_length=100, pattern=NO_NUL)


@router.post("/api/users", status_code=201, dependencies=[Depends(require("admin"))])
def create_user(data: UserIn, db: DbSession) -> UserOut:
    if users.get_user(db, data.username) is not None:
        raise InputError(f"user {data.username!r} exists", field="username")
    user = users.create_user(db, data.username, data.password, data.role)
    return UserOut(username=user.username, role=user.role)


@router.post("/api/users/{username}/tokens", status_code=201, dependencies=[Depends(require("admin"))])
def issue_token_for(username: str, data: TokenIn, db: DbSession) -> dict:
    user = users.get_user(db, username)
    if user is None:
        raise NotFoundError(f"no user {username!r}", field="username")
    return {"token": users.issue_token(db, user, data.name), "username": username}


@router.get("/api/me")
def me(user: CurrentUser) -> UserOut:
    return UserOut(username=user.username, role=user.role)


@router.get("/api/me/tokens")
def my_tokens(user: CurrentUser, db: DbSession) -> list[dict]:
    return [{"id": t.id, "name": t.name, "created_at": t.created_at, "revoked": t.revoked_at is not None}
            for t in users.list_tokens(db, user)]


@router.post("/api/me/tokens", status_code=201)
def new_token(data: TokenIn, user: CurrentUser, db: DbSession) -> dict:
    """A new API token for scripts; the secret is shown this once and stored hashed."""
    return {"token": users.issue_token(db, user, data.name)}


@router.delete("/api/me/tokens/{token_id}")
def revoke(token_id: int, user: CurrentUser, db: DbSession) -> dict:
    if not users.revoke_token(db, user, token_id):
        raise NotFoundError(f"no active token {token_id}", field="token_id")
    return {"revoked": token_id}
