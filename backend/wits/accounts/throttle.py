"""How many failed logins are allowed, and how long to wait after too many (no SQL, no HTTP).

Failures count per user name (a guessed password for one account) and per client address
(one machine trying many accounts). The address limit is higher because a team behind one
gateway or proxy shares an address.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime, timedelta


@dataclass(frozen=True)
class LoginLimits:
    per_name: int = 5        # failures for one user name, from anywhere ...
    per_address: int = 20    # ... or from one address, for any names ...
    window_s: float = 60.0   # ... within this many seconds

    @property
    def window(self) -> timedelta:
        return timedelta(seconds=self.window_s)


LIMITS = LoginLimits()


def seconds_to_wait(newest_failures: list[datetime], limit: int, window: timedelta, now: datetime) -> int | None:
    """Whole seconds until one more attempt is allowed, or None if it is allowed now.

    ``newest_failures`` are the failure times within the window, newest first (at most ``limit``
    of them are needed): once ``limit`` are within the window, the next attempt waits until the
    oldest of those leaves it.

    Examples
    --------
    >>> t0 = datetime(2030, 1, 1)
    >>> times = [t0 + timedelta(seconds=s) for s in (40, 30, 10)]
    >>> seconds_to_wait(times, 3, timedelta(seconds=60), now=t0 + timedelta(seconds=45))
    25
    >>> seconds_to_wait(times[:2], 3, timedelta(seconds=60), now=t0 + timedelta(seconds=45)) is None
    True
    """
    recent = [t for t in newest_failures if t > now - window]
    if len(recent) < limit:
        return None
    oldest_counted = sorted(recent, reverse=True)[limit - 1]
    return max(1, math.ceil((oldest_counted + window - now).total_seconds()))
