"""Open event sockets follow their account (docs/design.md §8.5): a socket is checked at its handshake
and again whenever its user's credentials or rights change, so a revoked token, a closed session, a
disabled account or a lowered role reaches the sockets already open, on every server process.

A change names the user (``storage.notify.account_changed``, in the transaction that makes it): this
process hears of it when the request commits (api/deps.py), the others by PostgreSQL ``NOTIFY``. Each
socket of that user then checks its credential again against the database. A socket also checks
every ``RECHECK_S`` (on SQLite, where other processes cannot notify, every ``SQLITE_RECHECK_S``) and
when its token or session expires, so a missed notification costs at most that long.
"""
from __future__ import annotations

import asyncio
import threading
from collections import defaultdict
from datetime import datetime

from ..storage.models import utcnow

RECHECK_S = 30.0  # PostgreSQL: every process hears every change; this only covers a listener reconnecting
SQLITE_RECHECK_S = 1.0  # SQLite: the only way a change made by another process arrives


class Follower:
    """One open socket of a user: whether its account changed since it last checked, and when it checks
    anyway (the next period, or its credential's expiry if sooner)."""

    def __init__(self, wake: asyncio.Event, period_s: float):
        self.loop = asyncio.get_running_loop()
        self.wake, self.period_s = wake, period_s
        self.changed = False
        self.due = 0.0

    def checked(self, until: datetime | None) -> None:
        """Checked now, with a credential valid ``until`` (None: for ever)."""
        wait = self.period_s
        if until is not None:
            wait = min(wait, max(0.0, (until - utcnow()).total_seconds()))
        self.due = self.loop.time() + wait

    def check_now(self) -> bool:
        """Whether to check now: the account changed (that change is then taken: one heard during the
        check asks for another), or the time came."""
        now, self.changed = self.changed or self.loop.time() >= self.due, False
        return now

    def _mark(self) -> None:
        self.changed = True
        self.wake.set()


class Accounts:
    """The open sockets of each user, woken to check again when that user's account changes.

    Examples
    --------
    >>> async def one_socket():
    ...     accounts, wake = Accounts(), asyncio.Event()
    ...     follower = accounts.follow_after(accounts.changes, 7, wake, period_s=30)
    ...     follower.checked(None)
    ...     accounts.changed(8)  # someone else: nothing to do
    ...     await asyncio.sleep(0)
    ...     before = follower.check_now()
    ...     accounts.changed(7)
    ...     await asyncio.sleep(0)
    ...     return before, follower.check_now(), wake.is_set()
    >>> asyncio.run(one_socket())
    (False, True, True)
    """

    def __init__(self):
        self._followers: dict[int, set[Follower]] = defaultdict(set)
        self._lock = threading.Lock()
        self.changes = 0  # how many changes were heard: one heard during a handshake's check is checked again

    def follow_after(self, changes: int, user_id: int, wake: asyncio.Event, period_s: float = RECHECK_S) -> Follower:
        """Follow a socket whose handshake read the database after ``changes`` changes were heard: if one
        was heard since, it may have been of this user and come too early to find the socket, so it
        checks again at once."""
        follower = self.follow(user_id, wake, period_s)
        if self.changes != changes:
            follower._mark()
        return follower

    def follow(self, user_id: int, wake: asyncio.Event, period_s: float = RECHECK_S) -> Follower:
        follower = Follower(wake, period_s)
        with self._lock:
            self._followers[user_id].add(follower)
        return follower

    def unfollow(self, user_id: int, follower: Follower) -> None:
        with self._lock:
            followers = self._followers.get(user_id)
            if followers is not None:
                followers.discard(follower)
                if not followers:
                    del self._followers[user_id]

    def changed(self, user_id: int) -> None:
        """``user_id``'s credentials or rights changed (from any thread: a request's, the listener's)."""
        with self._lock:
            self.changes += 1
            followers = list(self._followers.get(user_id, ()))
        for follower in followers:
            follower.loop.call_soon_threadsafe(follower._mark)
