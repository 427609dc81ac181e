"""Users and API tokens in the database (secrets only ever stored hashed)."""
from __future__ import annotations

from datetime import timezone

from sqlalchemy import func, select
from sqlalchemy.orm import Session, joinedload

from ..accounts import hash_password, hash_token, needs_rehash, new_api_token, new_secret, verify_password
from ..errors import AlreadyExistsError
from .values import storable
from .models import ApiToken, LoginSession, User, utcnow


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


def user_for_token(db: Session, secret: str) -> User | None:
    # One statement for the token and its user: every request with a token starts here.
    token = db.scalar(select(ApiToken).options(joinedload(ApiToken.user))
                      .where(ApiToken.token_hash == hash_token(secret), ApiToken.revoked_at.is_(None)))
    if token is None or token.user.disabled or (token.expires_at is not None and _aware(token.expires_at) <= utcnow()):
        return None
    return token.user


def _aware(moment):
    """SQLite gives back naive datetimes (stored as UTC)."""
    return moment if moment.tzinfo else moment.replace(tzinfo=timezone.utc)


def revoke_token(db: Session, user: User, token_id: int) -> bool:
    if not storable(token_id):
        return False
    token = db.scalar(select(ApiToken).where(ApiToken.id == token_id, ApiToken.user_id == user.id))
    if token is None or token.revoked_at is not None:
        return False
    token.revoked_at = utcnow()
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
