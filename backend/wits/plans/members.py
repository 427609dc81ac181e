"""Roles granted on one plan, on top of each user's global role (``/api/plans/{id}/members``).

Routes call these; the caller commits. An unknown user, or one without a role on the plan
when removing it, is a :class:`wits.errors.NotFoundError` naming ``username``.
"""
from __future__ import annotations

from ..errors import NotFoundError
from ..storage import accounts as users
from ..storage import plans as store
from .payloads import Member, MemberRemoved


def list_members(db, plan) -> list[Member]:
    """Every role granted on the plan.

    Examples
    --------
    >>> list_members(db, plan)                     # doctest: +SKIP
    [Member(username='ada', role='planner')]
    """
    return [Member(username=name, role=role) for name, role in store.members(db, plan.id)]


def _user(db, username: str):
    user = users.get_user(db, username)
    if user is None:
        raise NotFoundError(f"no user {username!r}", field="username")
    return user


def set_member(db, plan, username: str, role: str) -> Member:
    """Give ``username`` the role viewer, scientist or planner on the plan."""
    store.set_member(db, plan.id, _user(db, username).id, role)
    return Member(username=username, role=role)


def remove_member(db, plan, username: str) -> MemberRemoved:
    """Take back the role ``username`` has on the plan."""
    user = users.get_user(db, username)
    if user is None or not store.remove_member(db, plan.id, user.id):
        raise NotFoundError(f"{username!r} has no role on plan {plan.id}", field="username")
    return MemberRemoved(removed=username)
