"""PostgreSQL LISTEN/NOTIFY: other server processes hear of a plan change and of an account change
(a token revoked, an account disabled, a role changed) at commit time, and of who is on a plan
(presence, never stored) as it happens."""
from __future__ import annotations

import logging
import queue
import threading

from sqlalchemy import text
from sqlalchemy.engine import make_url

CHANNEL = "wits_plan_events"
PRESENCE_CHANNEL = "wits_presence"
ACCOUNTS_CHANNEL = "wits_accounts"
_CHANGED = "wits.changed_accounts"  # the users whose rights a session's transaction changed (Session.info)
log = logging.getLogger("wits.storage")


def notify(db, plan_id: int) -> None:
    """Queue a notification in the current transaction; PostgreSQL sends it on commit (never on rollback)."""
    if db.get_bind().dialect.name == "postgresql":
        db.execute(text("SELECT pg_notify(:channel, :payload)"), {"channel": CHANNEL, "payload": str(plan_id)})


def account_changed(db, user_id: int) -> None:
    """Say that ``user_id``'s credentials or rights change in this transaction: their open event sockets
    check again once it commits (other processes hear of it by NOTIFY, sent on commit, never on rollback;
    this one through :func:`changed_accounts`)."""
    db.info.setdefault(_CHANGED, set()).add(user_id)
    if db.get_bind().dialect.name == "postgresql":
        db.execute(text("SELECT pg_notify(:channel, :payload)"), {"channel": ACCOUNTS_CHANNEL, "payload": str(user_id)})


def changed_accounts(db) -> set[int]:
    """The users :func:`account_changed` named in ``db``'s transactions so far (and forgets them)."""
    return db.info.pop(_CHANGED, set())


def _dsn(url: str) -> str:
    return make_url(url).set(drivername="postgresql").render_as_string(hide_password=False)


class Listener:
    """A thread that LISTENs and calls ``callback(plan_id)`` for each plan event notification,
    ``on_presence(payload)`` for each presence one and ``on_account(user_id)`` for each account one."""

    def __init__(self, url: str, callback, on_presence=None, on_account=None):
        self.dsn = _dsn(url)
        self.callback = callback
        self.on_presence = on_presence
        self.on_account = on_account
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="wits-listen", daemon=True)
        self._ready = threading.Event()

    def start(self) -> "Listener":
        self._thread.start()
        self._ready.wait(10)
        return self

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(5)

    def _run(self) -> None:
        import psycopg

        while not self._stop.is_set():
            try:
                with psycopg.connect(self.dsn, autocommit=True) as conn:
                    conn.execute(f"LISTEN {CHANNEL}")
                    if self.on_presence:
                        conn.execute(f"LISTEN {PRESENCE_CHANNEL}")
                    if self.on_account:
                        conn.execute(f"LISTEN {ACCOUNTS_CHANNEL}")
                    self._ready.set()
                    while not self._stop.is_set():
                        for note in conn.notifies(timeout=0.5, stop_after=100):
                            if note.channel == PRESENCE_CHANNEL and self.on_presence:
                                self.on_presence(note.payload)
                            elif note.channel == ACCOUNTS_CHANNEL:
                                if self.on_account and note.payload.isdigit():
                                    self.on_account(int(note.payload))
                            elif note.payload.isdigit():
                                self.callback(int(note.payload))
            except Exception:  # the database went away: keep trying; polling covers the gap
                log.warning("LISTEN connection lost; retrying", exc_info=True)
                self._ready.set()
                self._stop.wait(1.0)


class Publisher:
    """A thread that sends presence notifications (``publish(payload)`` never waits on the database).

    Presence is best effort: with the database away, notifications are dropped, not queued up.
    """

    def __init__(self, url: str, channel: str = PRESENCE_CHANNEL, backlog: int = 1000):
        self.dsn, self.channel = _dsn(url), channel
        self._queue: queue.Queue = queue.Queue(backlog)
        self._thread = threading.Thread(target=self._run, name="wits-presence", daemon=True)

    def start(self) -> "Publisher":
        self._thread.start()
        return self

    def publish(self, payload: str) -> None:
        try:
            self._queue.put_nowait(payload)
        except queue.Full:
            pass

    def stop(self) -> None:
        self._queue.put(None)
        self._thread.join(5)

    def _run(self) -> None:
        import psycopg

        while True:
            try:
                with psycopg.connect(self.dsn, autocommit=True) as conn:
                    while (payload := self._queue.get()) is not None:
                        conn.execute("SELECT pg_notify(%s, %s)", (self.channel, payload))
                    return
            except Exception:  # noqa: BLE001 - the database went away: drop and reconnect
                log.warning("presence notifications lost; reconnecting", exc_info=True)
                threading.Event().wait(1.0)
