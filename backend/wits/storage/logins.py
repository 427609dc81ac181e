"""Failed logins in the database: what the login rate limit counts, across every server process.

A wrong current password given to change one's own password counts as a failed login for that name:
it is the same guess, made through a session or token that may have been stolen."""
from __future__ import annotations

from sqlalchemy import delete, select
from sqlalchemy.orm import Session, sessionmaker

from ..accounts.throttle import LIMITS, LoginLimits, seconds_to_wait
from ..errors import AuthError, InputError, RateLimitedError
from . import accounts
from .models import LoginFailure, User, utcnow


def _newest(db: Session, column, value: str, limits: LoginLimits, count: int, now) -> list:
    return list(db.scalars(select(LoginFailure.failed_at)
                           .where(column == value, LoginFailure.failed_at > now - limits.window)
                           .order_by(LoginFailure.failed_at.desc()).limit(count)))


def wait_seconds(db: Session, username: str, address: str, limits: LoginLimits = LIMITS) -> int | None:
    """Seconds until a login for ``username`` from ``address`` may be tried again, or None (now)."""
    now = utcnow()
    waits = [seconds_to_wait(_newest(db, LoginFailure.username, username, limits, limits.per_name, now),
                             limits.per_name, limits.window, now),
             seconds_to_wait(_newest(db, LoginFailure.address, address, limits, limits.per_address, now),
                             limits.per_address, limits.window, now)]
    waits = [w for w in waits if w is not None]
    return max(waits) if waits else None


def refuse_while_locked(db: Session, username: str, address: str, limits: LoginLimits, what: str,
                        field: str | None = None) -> None:
    """:class:`~wits.errors.RateLimitedError` while ``username`` or ``address`` has failed too often."""
    wait = wait_seconds(db, username, address, limits)
    if wait is not None:
        raise RateLimitedError(f"too many failed {what}; try again in {wait} s", retry_after=wait, field=field)


def record_failure(sessions: sessionmaker[Session], username: str, address: str,
                   limits: LoginLimits = LIMITS) -> None:
    """Count a failed login, in a transaction of its own: the request's own one rolls back with the 401."""
    now = utcnow()
    with sessions.begin() as db:
        db.execute(delete(LoginFailure).where(LoginFailure.failed_at <= now - limits.window))
        db.add(LoginFailure(username=username[:64], address=address[:64], failed_at=now))


def forget_failures(db: Session, username: str, address: str) -> None:
    """After a successful login: this name's failures from this address no longer count (others' still do)."""
    db.execute(delete(LoginFailure).where(LoginFailure.username == username, LoginFailure.address == address))


def log_in(db: Session, sessions: sessionmaker[Session], username: str, password: str, address: str,
           limits: LoginLimits = LIMITS) -> tuple[User, str, str]:
    """A browser login attempt from ``address``: ``(user, session cookie secret, CSRF token)``.

    Refused with :class:`~wits.errors.RateLimitedError` while the name or the address has failed too
    often, and with :class:`~wits.errors.AuthError` naming ``password`` for a wrong one (counted in a
    transaction of its own, so the refusal's rollback keeps it).

    Examples
    --------
    >>> user, secret, csrf = log_in(db, sessions, "admin", password, "127.0.0.1")  # doctest: +SKIP
    """
    refuse_while_locked(db, username, address, limits, "logins")
    user = accounts.authenticate(db, username, password)
    if user is None:
        record_failure(sessions, username, address, limits)
        raise AuthError("wrong user name or password", field="password")
    forget_failures(db, username, address)
    secret, csrf = accounts.open_session(db, user)
    return user, secret, csrf


def change_password(db: Session, sessions: sessionmaker[Session], user: User, current: str, new: str,
                    keep_secret: str | None, address: str, limits: LoginLimits = LIMITS) -> int:
    """:func:`accounts.change_password` under the login rate limit: refused with
    :class:`~wits.errors.RateLimitedError` while ``user``'s name or ``address`` has failed too often;
    a wrong ``current`` is counted as a failed login (in a transaction of its own). Returns the
    number of the user's other browser sessions closed.

    Examples
    --------
    >>> change_password(db, sessions, user, "old secret", "new secret", cookie, "127.0.0.1")  # doctest: +SKIP
    1
    """
    refuse_while_locked(db, user.username, address, limits, "password attempts", field="current_password")
    try:
        closed = accounts.change_password(db, user, current, new, keep_secret)
    except InputError as e:
        if e.field == "current_password":
            record_failure(sessions, user.username, address, limits)
        raise
    forget_failures(db, user.username, address)
    return closed
