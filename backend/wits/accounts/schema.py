"""Pydantic models of the account resources: logins and sessions, users, API tokens.

The API takes and answers these and :class:`wits.Client` returns them (one class for both).
"""
from __future__ import annotations

from datetime import datetime, timedelta, timezone
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

from ..validation import NO_NUL

Role = Literal["viewer", "scientist", "planner", "admin"]


class LoginIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    username: str = Field(min_length=1, max_length=64)
    password: str = Field(min_length=1, max_length=200)


class Session(BaseModel):
    """Who is logged in, and the session's CSRF token (send it as ``X-CSRF-Token`` on every change).

    ``csrf_token`` is null when the caller is authenticated by an API token, not a session.
    """

    username: str
    role: Role
    csrf_token: str | None


class LoggedOut(BaseModel):
    logged_out: bool


class UserIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    username: str = Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_.@-]+$")
    password: str = Field(min_length=10, max_length=200)
    role: Role


class User(BaseModel):
    """An account: its name and global role."""

    username: str
    role: Role


class Account(User):
    """An account as an admin sees it (``GET /api/users``)."""

    disabled: bool
    created_at: datetime


class AccountChange(BaseModel):
    """``PATCH /api/users/{username}`` (admin): any of a new global role, disabled or not, a new password.
    Disabling an account or setting its password closes its browser sessions."""

    model_config = ConfigDict(extra="forbid")
    role: Role | None = None
    disabled: bool | None = Field(None, strict=True)  # true or false, not "yes" or 1
    password: str | None = Field(None, min_length=10, max_length=200)


class PasswordChange(BaseModel):
    """``POST /api/me/password``: the current password, and the new one (10 characters or more)."""

    model_config = ConfigDict(extra="forbid")
    current_password: str = Field(min_length=1, max_length=200)
    new_password: str = Field(min_length=10, max_length=200)


class PasswordChanged(BaseModel):
    changed: bool
    sessions_closed: int = Field(description="the other browser sessions of this account, now closed")


UserOut = User  # its former name


class TokenIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field("", max_length=100, pattern=NO_NUL)
    expires_in_days: int | None = Field(None, ge=1, le=3650, description="valid this many days; null: until revoked")

    @field_validator("expires_in_days", mode="before")
    @classmethod
    def _integral(cls, value):
        return int(value) if isinstance(value, float) and value.is_integer() else value

    def expires_at(self) -> datetime | None:
        return None if self.expires_in_days is None else datetime.now(timezone.utc) + timedelta(days=self.expires_in_days)


class Token(BaseModel):
    """An API token as listed: never its secret."""

    id: int
    name: str
    prefix: str = Field(description="its first characters (\"wits_3fQa\"), to tell it apart; empty for tokens "
                                    "made before tokens had a prefix")
    created_at: datetime
    expires_at: datetime | None = Field(description="when it stops working; null: until revoked")
    revoked: bool


class NewToken(BaseModel):
    """A new API token: the secret (``wits_`` and 40 base62 characters), shown this once (only its hash
    is stored)."""

    token: str
    expires_at: datetime | None = None


class IssuedToken(NewToken):
    """An API token an admin made for another user."""

    username: str


class Revoked(BaseModel):
    revoked: int = Field(description="the id of the token revoked")
