"""Users and API tokens in the database (secrets only ever stored hashed)."""
from __future__ import annotations

from datetime import datetime

from sqlalchemy import func, select
from sqlalchemy.orm import Session, joinedload

from ..accounts import hash_password, hash_token, needs_rehash, new_api_token, new_secret, verify_password
from ..errors import AlreadyExistsError, ForbiddenError, InputError, NotFoundError
from .values import storable
from .models import ApiToken, LoginSession, User, utcnow
from .notify import account_changed


def count_users(db: Session) -> int:
    return db.scalar(select(func.count()).select_from(User))


def create_user(db: Session, username: str, password: str, role: str) -> User:
    """A new account; a name already taken is an :class:`~wits.errors.AlreadyExistsError` on ``username``."""
    if get_user(db, username) is not None:
        raise AlreadyExistsError(f"user {username!r} exists", field="username")
    user = User(username=username, password_hash=hash_password(password), role=role)
    db.add(user)
    db.flush()
    return user


def get_user(db: Session, username: str) -> User | None:
    return db.scalar(select(User).where(User.username == username))


def user_named(db: Session, username: str) -> User:
    """The user ``username``, or :class:`~wits.errors.NotFoundError` naming ``username``."""
    user = get_user(db, username)
    if user is None:
        raise NotFoundError(f"no user {username!r}", field="username")
    return user


_NOBODY: list[str] = []  # a hash to check unknown names against, made once with today's parameters


def authenticate(db: Session, username: str, password: str) -> User | None:
    """The user if the password is theirs (and the account enabled); a hash from before today's
    parameters (scrypt, or weaker argon2) is replaced by a new one on the way."""
    user = get_user(db, username)
    if user is None:
        # Check a password even for unknown names, so the time taken does not tell which names exist.
        _NOBODY or _NOBODY.append(hash_password(new_secret()))
        verify_password(password, _NOBODY[0])
        return None
    if not verify_password(password, user.password_hash) or user.disabled:
        return None
    if needs_rehash(user.password_hash):
        user.password_hash = hash_password(password)
    return user


def issue_token(db: Session, user: User, name: str = "", secret: str | None = None,
                expires_at=None) -> str:
    """Create an API token for ``user`` (valid until ``expires_at``, or for ever); returns the secret
    (shown once, stored hashed; its first 9 characters are kept to tell tokens apart)."""
    secret = secret or new_api_token()
    db.add(ApiToken(user_id=user.id, name=name, token_hash=hash_token(secret), prefix=secret[:9],
                    expires_at=expires_at))
    db.flush()
    return secret


def _valid_token(db: Session, secret: str) -> ApiToken | None:
    # One statement for the token and its user: every request with a token starts here.
    token = db.scalar(select(ApiToken).options(joinedload(ApiToken.user))
                      .where(ApiToken.token_hash == hash_token(secret), ApiToken.revoked_at.is_(None)))
    if token is None or token.user.disabled or (token.expires_at is not None and token.expires_at <= utcnow()):
        return None
    return token


def user_for_token(db: Session, secret: str) -> User | None:
    token = _valid_token(db, secret)
    return token.user if token else None


def credential(db: Session, kind: str, secret: str) -> tuple[User, datetime | None] | None:
    """The user an API token (``kind`` ``"token"``) or a browser session secret (``"cookie"``) stands
    for now, and until when (None: for ever); None if it stands for nobody (unknown, revoked, closed,
    expired, or the account disabled). What an open event socket checks again (api/socket_access.py)."""
    if kind == "token":
        token = _valid_token(db, secret)
        return (token.user, token.expires_at) if token else None
    session = session_for(db, secret) if kind == "cookie" else None
    return (session.user, session.expires_at) if session else None


def revoke_token(db: Session, user: User, token_id: int) -> bool:
    if not storable(token_id):
        return False
    token = db.scalar(select(ApiToken).where(ApiToken.id == token_id, ApiToken.user_id == user.id))
    if token is None or token.revoked_at is not None:
        return False
    token.revoked_at = utcnow()
    account_changed(db, user.id)
    return True


def list_tokens(db: Session, user: User) -> list[ApiToken]:
    return list(db.scalars(select(ApiToken).where(ApiToken.user_id == user.id).order_by(ApiToken.id)))


SESSION_HOURS = 12


def open_session(db: Session, user: User) -> tuple[str, str]:
    """A browser session: returns (cookie secret, CSRF token); only the secret's hash is stored."""
    from datetime import timedelta

    secret, csrf = new_secret(), new_secret()
    db.add(LoginSession(user_id=user.id, session_hash=hash_token(secret), csrf_token=csrf,
                        expires_at=utcnow() + timedelta(hours=SESSION_HOURS)))
    db.flush()
    return secret, csrf


def session_for(db: Session, secret: str) -> LoginSession | None:
    record = db.scalar(select(LoginSession).options(joinedload(LoginSession.user))
                       .where(LoginSession.session_hash == hash_token(secret)))
    if record is None or record.user.disabled:
        return None
    return record if record.expires_at > utcnow() else None


def close_session(db: Session, secret: str) -> None:
    record = db.scalar(select(LoginSession).where(LoginSession.session_hash == hash_token(secret)))
    if record is not None:
        db.delete(record)
        account_changed(db, record.user_id)


def list_users(db: Session) -> list[User]:
    return list(db.scalars(select(User).order_by(User.username)))


def close_sessions(db: Session, user: User, keep_secret: str | None = None) -> int:
    """Close the user's browser sessions but the one of ``keep_secret``; returns how many were closed."""
    keep = hash_token(keep_secret) if keep_secret else None
    closed = 0
    for record in db.scalars(select(LoginSession).where(LoginSession.user_id == user.id)):
        if record.session_hash != keep:
            db.delete(record)
            closed += 1
    if closed:
        account_changed(db, user.id)
    return closed


def set_password(db: Session, user: User, password: str) -> None:
    user.password_hash = hash_password(password)


def change_password(db: Session, user: User, current: str, new: str, keep_secret: str | None) -> int:
    """The user's own password change: ``current`` must be right (an InputError naming
    ``current_password`` if not); every other browser session of theirs is closed. Returns how many."""
    if not verify_password(current, user.password_hash):
        raise InputError("that is not your current password", field="current_password")
    if new == current:
        raise InputError("the new password is the current one", field="new_password")
    set_password(db, user, new)
    return close_sessions(db, user, keep_secret)


def change_account(db: Session, admin: User, username: str, role=None, disabled=None, password=None) -> User:
    """An admin's change of another account (global role, disabled, a new password). An admin cannot
    demote or disable themselves (another admin can), so a team never locks out its last admin by a
    slip. Disabling or a new password closes the account's browser sessions."""
    user = user_named(db, username)
    if user.id == admin.id and ((role is not None and role != "admin") or disabled):
        raise ForbiddenError("you cannot demote or disable your own account; another admin can", field="username")
    if role is not None:
        user.role = role
    if disabled is not None:
        user.disabled = disabled
    if password is not None:
        set_password(db, user, password)
    if disabled or password is not None:
        close_sessions(db, user)
    account_changed(db, user.id)  # its open event sockets check their rights again
    return user
