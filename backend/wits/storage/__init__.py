"""Persistence: the only package that knows SQL (SQLAlchemy 2 + Alembic)."""
from .db import make_engine, migrate, read_snapshot, session_factory, startup_lock

__all__ = ["make_engine", "migrate", "read_snapshot", "session_factory", "startup_lock"]
