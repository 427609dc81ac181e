from fastapi import APIRouter, Depends

from ...accounts.schema import IssuedToken, NewToken, Revoked, Token, TokenIn, User, UserIn
from ...errors import NotFoundError
from ...storage import accounts as users
from ..deps import CurrentUser, DbSession, require

router = APIRouter(tags=["accounts"])


@router.post("/api/users", status_code=201, dependencies=[Depends(require("admin"))],
             responses={409: {"description": "a user of that name exists (code exists, field username)"}})
def create_user(data: UserIn, db: DbSession) -> User:
    user = users.create_user(db, data.username, data.password, data.role)
    return User(username=user.username, role=user.role)


@router.post("/api/users/{username}/tokens", status_code=201, dependencies=[Depends(require("admin"))])
def issue_token_for(username: str, data: TokenIn, db: DbSession) -> IssuedToken:
    user = users.get_user(db, username)
    if user is None:
        raise NotFoundError(f"no user {username!r}", field="username")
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
