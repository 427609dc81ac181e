"""Tables (SQLAlchemy 2): accounts, terrains, plans with their hazards, and the change log."""
from __future__ import annotations

from datetime import datetime, timezone

from sqlalchemy import (JSON, DateTime, Float, ForeignKey, Index, Integer, LargeBinary, String, Text, TypeDecorator,
                        UniqueConstraint)
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship


def utcnow() -> datetime:
    return datetime.now(timezone.utc)


class UTCDateTime(TypeDecorator):
    """Timestamps in UTC on every backend: SQLite stores no zone, so it is put back on load."""

    impl = DateTime(timezone=True)
    cache_ok = True

    def process_result_value(self, value, dialect):
        return value.replace(tzinfo=timezone.utc) if value is not None and value.tzinfo is None else value


class Base(DeclarativeBase):
    type_annotation_map = {dict: JSON, list: JSON, datetime: UTCDateTime}


class User(Base):
    __tablename__ = "users"
    id: Mapped[int] = mapped_column(primary_key=True)
    username: Mapped[str] = mapped_column(String(64), unique=True)
    password_hash: Mapped[str] = mapped_column(String(255))
    role: Mapped[str] = mapped_column(String(16))  # global role: viewer | scientist | planner | admin
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    disabled: Mapped[bool] = mapped_column(default=False)


class ApiToken(Base):
    __tablename__ = "api_tokens"
    id: Mapped[int] = mapped_column(primary_key=True)
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"), index=True)
    name: Mapped[str] = mapped_column(String(100), default="")
    token_hash: Mapped[str] = mapped_column(String(64), unique=True)  # sha256 of the secret
    prefix: Mapped[str] = mapped_column(String(16), default="", server_default="")  # "wits_3fQa": to tell them apart
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    expires_at: Mapped[datetime | None] = mapped_column(default=None)
    revoked_at: Mapped[datetime | None] = mapped_column(default=None)
    user: Mapped[User] = relationship()


class LoginSession(Base):
    __tablename__ = "sessions"
    id: Mapped[int] = mapped_column(primary_key=True)
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"), index=True)
    session_hash: Mapped[str] = mapped_column(String(64), unique=True)
    csrf_token: Mapped[str] = mapped_column(String(64))
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    expires_at: Mapped[datetime] = mapped_column()
    user: Mapped[User] = relationship()


class LoginFailure(Base):
    """One failed login, kept for the rate limit's window (in the database, so every replica counts it)."""

    __tablename__ = "login_failures"
    __table_args__ = (Index("ix_login_failures_username_at", "username", "failed_at"),
                      Index("ix_login_failures_address_at", "address", "failed_at"))
    id: Mapped[int] = mapped_column(primary_key=True)
    username: Mapped[str] = mapped_column(String(64))
    address: Mapped[str] = mapped_column(String(64))
    failed_at: Mapped[datetime] = mapped_column(default=utcnow, index=True)


class TerrainRecord(Base):
    __tablename__ = "terrains"
    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(200))
    kind: Mapped[str] = mapped_column(String(16))  # synthetic | upload | file (registered in place)
    params: Mapped[dict] = mapped_column(default=dict)  # generator seed/size/cell, or the sources as given
    dem_file: Mapped[str | None] = mapped_column(String(80), default=None)  # content hash in the data dir
    ortho_file: Mapped[str | None] = mapped_column(String(80), default=None)
    info: Mapped[dict] = mapped_column(default=dict)  # bounds, shape, cell size, z range, crs, body
    created_by: Mapped[int | None] = mapped_column(ForeignKey("users.id", ondelete="SET NULL"), default=None)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    # Preparation of the tile files (docs/tiles.md): preparing -> ready | failed, with its progress 0..1.
    status: Mapped[str] = mapped_column(String(16), default="preparing")
    progress: Mapped[float] = mapped_column(Float, default=0.0)
    error: Mapped[str | None] = mapped_column(Text, default=None)
    version: Mapped[str] = mapped_column(String(16), default="")  # content hash: names tiles/{version}/


class PlanRecord(Base):
    __tablename__ = "plans"
    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(200))
    terrain_id: Mapped[int] = mapped_column(ForeignKey("terrains.id", ondelete="RESTRICT"), index=True)
    rover: Mapped[dict] = mapped_column()  # {"key": "m2020"} or {"geometry": {...}}
    settings: Mapped[dict] = mapped_column()
    waypoints: Mapped[list] = mapped_column(default=list)
    revision: Mapped[int] = mapped_column(Integer, default=1)
    # Object versions (docs/design.md §8.1): the revision of each part's last change. A write names the
    # version it saw, and only a change of the same part since is a conflict.
    version: Mapped[int] = mapped_column(Integer, default=1)  # name and rover
    settings_version: Mapped[int] = mapped_column(Integer, default=1)
    waypoints_version: Mapped[int] = mapped_column(Integer, default=1)
    created_by: Mapped[int | None] = mapped_column(ForeignKey("users.id", ondelete="SET NULL"), default=None)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    updated_at: Mapped[datetime] = mapped_column(default=utcnow)
    # Status (docs/approval.md): draft | approved | sent | executed, with the revision approved and the
    # revision sent. approved_by is a username, like the authors of hazards and events.
    status: Mapped[str] = mapped_column(String(16), default="draft", server_default="draft")
    approved_revision: Mapped[int | None] = mapped_column(Integer, default=None)
    approved_by: Mapped[str | None] = mapped_column(String(64), default=None)
    approved_at: Mapped[datetime | None] = mapped_column(default=None)
    sent_revision: Mapped[int | None] = mapped_column(Integer, default=None)
    sent_at: Mapped[datetime | None] = mapped_column(default=None)
    sent_job_id: Mapped[int | None] = mapped_column(Integer, default=None)  # the drive job; no key: jobs go
    executed_at: Mapped[datetime | None] = mapped_column(default=None)
    hazards: Mapped[list["HazardRecord"]] = relationship(back_populates="plan", cascade="all, delete-orphan",
                                                         order_by="HazardRecord.id")


class PlanMember(Base):
    """A role on one plan, granted on top of the user's global role."""

    __tablename__ = "plan_members"
    __table_args__ = (UniqueConstraint("plan_id", "user_id"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = mapped_column(ForeignKey("plans.id", ondelete="CASCADE"))
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"))
    role: Mapped[str] = mapped_column(String(16))


class HazardRecord(Base):
    __tablename__ = "hazards"
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = mapped_column(ForeignKey("plans.id", ondelete="CASCADE"), index=True)
    x: Mapped[float] = mapped_column(Float)
    y: Mapped[float] = mapped_column(Float)
    z: Mapped[float | None] = mapped_column(Float, default=None)
    radius: Mapped[float] = mapped_column(Float)
    comment: Mapped[str] = mapped_column(Text, default="")
    source: Mapped[str] = mapped_column(String(8), default="manual")
    author: Mapped[str] = mapped_column(String(64), default="")
    version: Mapped[int] = mapped_column(Integer, default=1)  # the plan revision of its last change
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    updated_at: Mapped[datetime] = mapped_column(default=utcnow)
    plan: Mapped[PlanRecord] = relationship(back_populates="hazards")


class PlanEvent(Base):
    """One change to a plan: the log behind revisions and the live stream."""

    __tablename__ = "plan_events"
    __table_args__ = (Index("ix_plan_events_plan_revision", "plan_id", "revision"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = mapped_column(ForeignKey("plans.id", ondelete="CASCADE"))
    revision: Mapped[int] = mapped_column(Integer)
    kind: Mapped[str] = mapped_column(String(32))
    payload: Mapped[dict] = mapped_column(default=dict)
    author: Mapped[str] = mapped_column(String(64), default="")
    created_at: Mapped[datetime] = mapped_column(default=utcnow)


class JobRecord(Base):
    """Long work run in the background (docs/design.md §8.7): its state, progress and outcome."""

    __tablename__ = "jobs"
    __table_args__ = (Index("ix_jobs_state_id", "state", "id"), Index("ix_jobs_user_state", "user_id", "state"))
    id: Mapped[int] = mapped_column(primary_key=True)
    kind: Mapped[str] = mapped_column(String(32))
    state: Mapped[str] = mapped_column(String(16), default="queued")  # queued | running | done | failed | cancelled
    progress: Mapped[float] = mapped_column(Float, default=0.0)
    params: Mapped[dict] = mapped_column(default=dict)
    result: Mapped[dict | None] = mapped_column(JSON, default=None)
    error: Mapped[str | None] = mapped_column(Text, default=None)
    user_id: Mapped[int | None] = mapped_column(ForeignKey("users.id", ondelete="SET NULL"), default=None)
    plan_id: Mapped[int | None] = mapped_column(ForeignKey("plans.id", ondelete="CASCADE"), default=None)
    # The terrain a preparation job prepares (its record's status follows the job: terrains/preparation.py).
    terrain_id: Mapped[int | None] = mapped_column(ForeignKey("terrains.id", ondelete="CASCADE"), default=None,
                                                   index=True)
    cancel_requested: Mapped[bool] = mapped_column(default=False)
    attempts: Mapped[int] = mapped_column(Integer, default=0)
    worker: Mapped[str | None] = mapped_column(String(40), default=None)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    started_at: Mapped[datetime | None] = mapped_column(default=None)
    finished_at: Mapped[datetime | None] = mapped_column(default=None)
    heartbeat_at: Mapped[datetime | None] = mapped_column(default=None)


class DriveRecord(Base):
    """One executed drive of a plan: its telemetry (docs/telemetry.md), who stored it and when."""

    __tablename__ = "drives"
    id: Mapped[int] = mapped_column(primary_key=True)
    plan_id: Mapped[int] = mapped_column(ForeignKey("plans.id", ondelete="CASCADE"), index=True)
    plan_revision: Mapped[int] = mapped_column(Integer)  # the revision it executed: the one sent, else current
    name: Mapped[str] = mapped_column(String(200))
    sol: Mapped[int | None] = mapped_column(Integer, default=None)
    source: Mapped[str] = mapped_column(String(64), default="")
    format: Mapped[str] = mapped_column(String(16))  # csv | jsonl | rosbag2 | columns (the simulator's)
    samples: Mapped[int] = mapped_column(Integer)
    duration_s: Mapped[float] = mapped_column(Float)
    distance_m: Mapped[float] = mapped_column(Float)
    summary: Mapped[dict] = mapped_column(default=dict)  # first and last pose, the columns present
    # The columns as an Arrow IPC stream (wits.telemetry.ipc); read only when a drive is opened.
    columns: Mapped[bytes] = mapped_column(LargeBinary, deferred=True)
    created_by: Mapped[str] = mapped_column(String(64), default="")  # a username, like the authors of events
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
