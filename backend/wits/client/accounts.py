"""Client methods for who is calling, API tokens, users (admin) and the rover presets."""
from __future__ import annotations

from ..rover.geometry import RoverGeometry
from .http import Transport
from .models import Member, Token, User


class AccountMethods:
    _t: Transport

    def health(self) -> dict:
        """``GET /api/health``: ``{"status": "ok", "version": ...}`` (needs no token)."""
        return self._t.json("GET", "/api/health")

    def me(self) -> User:
        """The user this client's token belongs to."""
        return User.model_validate(self._t.json("GET", "/api/me"))

    def tokens(self) -> list[Token]:
        """This user's API tokens (never their secrets)."""
        return [Token.model_validate(t) for t in self._t.json("GET", "/api/me/tokens")]

    def create_token(self, name: str = "", expires_in_days: int | None = None) -> str:
        """A new API token for this user (``wits_…``; valid ``expires_in_days``, or until revoked); the
        secret is returned this once."""
        body = {"name": name, **({"expires_in_days": expires_in_days} if expires_in_days is not None else {})}
        return self._t.json("POST", "/api/me/tokens", json=body)["token"]

    def revoke_token(self, token_id: int) -> None:
        self._t.json("DELETE", f"/api/me/tokens/{int(token_id)}")

    def create_user(self, username: str, password: str, role: str) -> User:
        """Admin: a new account (role viewer, scientist, planner or admin; password of 10+ characters); a taken
        name raises :class:`~wits.errors.AlreadyExistsError`."""
        body = {"username": username, "password": password, "role": role}
        return User.model_validate(self._t.json("POST", "/api/users", json=body))

    def issue_token(self, username: str, name: str = "", expires_in_days: int | None = None) -> str:
        """Admin: a new API token for another user; the secret is returned this once."""
        body = {"name": name, **({"expires_in_days": expires_in_days} if expires_in_days is not None else {})}
        return self._t.json("POST", f"/api/users/{username}/tokens", json=body)["token"]

    def members(self, plan_id: int) -> list[Member]:
        """Roles granted on one plan, on top of each user's global role."""
        return [Member.model_validate(m) for m in self._t.json("GET", f"/api/plans/{int(plan_id)}/members")]

    def set_member(self, plan_id: int, username: str, role: str) -> Member:
        """Planner: give ``username`` the role viewer, scientist or planner on this plan."""
        body = self._t.json("PUT", f"/api/plans/{int(plan_id)}/members/{username}", json={"role": role})
        return Member.model_validate(body)

    def remove_member(self, plan_id: int, username: str) -> None:
        self._t.json("DELETE", f"/api/plans/{int(plan_id)}/members/{username}")

    def rovers(self) -> list[RoverGeometry]:
        """The rover presets with their full geometry."""
        return [RoverGeometry.model_validate(r) for r in self._t.json("GET", "/api/rovers")]

    def rover(self, key: str) -> RoverGeometry:
        """One preset's geometry; an unknown key raises :class:`~wits.errors.NotFoundError`."""
        return RoverGeometry.model_validate(self._t.json("GET", f"/api/rovers/{key}"))


def token_from_password(url: str | None, username: str, password: str, name: str, timeout: float) -> str:
    """Log in as a browser would, make an API token, log out; the password is not kept."""
    login = Transport(url, token="", timeout=timeout)
    try:
        session = login.json("POST", "/api/auth/login", json={"username": username, "password": password})
        csrf = {"X-CSRF-Token": session["csrf_token"]}
        token = login.json("POST", "/api/me/tokens", json={"name": name}, headers=csrf)["token"]
        login.request("POST", "/api/auth/logout", headers=csrf)
        return token
    finally:
        login.close()
