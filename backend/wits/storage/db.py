"""Engines and sessions; SQLite runs in WAL mode with foreign keys on."""
from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path

from sqlalchemy import create_engine, event, inspect, make_url, pool, text
from sqlalchemy.engine import Engine
from sqlalchemy.orm import Session, sessionmaker

from .values import refuse_nul


# Connections a process keeps open; api/gate.py admits fewer requests than this. They stay open: an
# overflow connection is closed when it comes back, and under load that meant a new PostgreSQL
# connection (a backend process forked, authenticated) for many requests. The small overflow is a
# reserve for what the gate does not count (a socket's authorisation, the job runner).
POOL_SIZE, POOL_OVERFLOW = 20, 5
POOL_CONNECTIONS = POOL_SIZE


def make_engine(url: str) -> Engine:
    """An engine for ``url``: SQLite gets WAL, a busy timeout and enforced foreign keys."""
    if url.startswith("sqlite"):
        engine = create_engine(url, connect_args={"check_same_thread": False, "timeout": 30},
                               pool_size=POOL_SIZE, max_overflow=POOL_OVERFLOW)

        @event.listens_for(engine, "connect")
        def _pragmas(dbapi_conn, _record):
            cur = dbapi_conn.cursor()
            cur.execute("PRAGMA journal_mode=WAL")
            cur.execute("PRAGMA foreign_keys=ON")
            cur.execute("PRAGMA synchronous=NORMAL")
            cur.close()

        event.listen(engine, "before_cursor_execute", refuse_nul)
        return engine
    engine = create_engine(url, pool_pre_ping=True, pool_size=POOL_SIZE, max_overflow=POOL_OVERFLOW)
    event.listen(engine, "before_cursor_execute", refuse_nul)
    return engine


def read_snapshot(db: Session) -> None:
    """Make every later read of ``db``'s transaction see the database as of its first read.

    For requests that only read. Without it each statement sees what was committed before it ran:
    PostgreSQL's READ COMMITTED takes a snapshot per statement, and Python's sqlite3 sends no BEGIN
    before a SELECT. A plan read by one statement and its hazards by the next could then belong to
    two revisions, and a simulation of revision N could be computed from the hazards of N + 1.
    PostgreSQL gets REPEATABLE READ for this transaction (one statement; not the connection's
    setting, which would cost a second one to reset when it goes back to the pool); SQLite an explicit
    (deferred) BEGIN, whose first read fixes the snapshot in WAL mode. Call it before the session's
    first query.

    Examples
    --------
    >>> import tempfile
    >>> engine = make_engine(f"sqlite:///{tempfile.mkdtemp()}/snapshot.db")
    >>> with session_factory(engine)() as db:
    ...     read_snapshot(db)
    ...     db.connection().connection.dbapi_connection.in_transaction
    True
    """
    if db.get_bind().dialect.name == "postgresql":
        db.execute(text("SET TRANSACTION ISOLATION LEVEL REPEATABLE READ"))
    else:
        db.connection().exec_driver_sql("BEGIN")


def session_factory(engine: Engine) -> sessionmaker[Session]:
    return sessionmaker(engine, expire_on_commit=False)


# The newest migration's revision (migrations/versions/); tests/test_migrations.py checks it is Alembic's head.
HEAD_REVISION = "0010"


def revision_of(url: str) -> str | None:
    """The schema revision Alembic stamped in the database at ``url``; None on an empty database.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     before = revision_of(f"sqlite:///{d}/wits.db")
    ...     migrate(f"sqlite:///{d}/wits.db")
    ...     before, revision_of(f"sqlite:///{d}/wits.db") == HEAD_REVISION
    (None, True)
    """
    engine = create_engine(url, poolclass=pool.NullPool)
    try:
        with engine.connect() as conn:
            if not inspect(conn).has_table("alembic_version"):
                return None
            return conn.execute(text("SELECT version_num FROM alembic_version")).scalar()
    finally:
        engine.dispose()


def migrate(url: str) -> None:
    """Bring the database at ``url`` to the newest schema (Alembic ``upgrade head``). A database at the head
    already is left as it is without loading Alembic (a restart, a second replica: half a second less)."""
    if revision_of(url) == HEAD_REVISION:
        return
    from alembic import command
    from alembic.config import Config

    cfg = Config()
    cfg.set_main_option("script_location", str(Path(__file__).parent / "migrations"))
    cfg.set_main_option("sqlalchemy.url", url.replace("%", "%%"))
    command.upgrade(cfg, "head")


# Any fixed 64-bit number: the PostgreSQL advisory lock that serialises server start-ups.
STARTUP_LOCK_KEY = 0x77697473_0001


@contextmanager
def startup_lock(url: str):
    """Held while one server process migrates and bootstraps, so replicas started at once take turns.

    PostgreSQL: a session-level advisory lock on a connection of its own (released
    at once if the process dies). SQLite: an exclusive ``flock`` on a file beside
    the database. The second process then finds the schema current and the admin
    present, and does nothing.

    Example
    -------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     with startup_lock(f"sqlite:///{d}/wits.db"):
    ...         pass
    """
    if url.startswith("postgresql"):
        engine = create_engine(url, poolclass=pool.NullPool)
        try:
            with engine.connect().execution_options(isolation_level="AUTOCOMMIT") as conn:
                conn.execute(text("SELECT pg_advisory_lock(:key)"), {"key": STARTUP_LOCK_KEY})
                try:
                    yield
                finally:
                    conn.execute(text("SELECT pg_advisory_unlock(:key)"), {"key": STARTUP_LOCK_KEY})
        finally:
            engine.dispose()
        return
    database = make_url(url).database if url.startswith("sqlite") else None
    if not database or database == ":memory:":
        yield
        return
    import fcntl

    with open(f"{database}.startup-lock", "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
