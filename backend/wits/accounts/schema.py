"""Pydantic models of the account resources: logins and sessions, users, API tokens.

The API takes and answers these and :class:`wits.Client` returns them (one class for both).
"""
from __future__ import annotations

from datetime import datetime
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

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


UserOut = User  # its former name


class TokenIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field("", max_length=100, pattern=NO_NUL)


class Token(BaseModel):
    """An API token as listed: never its secret."""

    id: int
    name: str
    created_at: datetime
    revoked: bool


class NewToken(BaseModel):
    """A new API token: the secret, shown this once (only its hash is stored)."""

    token: str


class IssuedToken(NewToken):
    """An API token an admin made for another user."""

    username: str


class Revoked(BaseModel):
    revoked: int = Field(description="the id of the token revoked")
