"""What a write is based on, and the rule that refuses it (docs/design.md §8.1 "Versions").

Two forms, both in ``If-Match``:

- ``"<N>"`` (or ``revision`` in the body): the **plan revision** N. The whole plan must still be at
  N: any change anywhere refuses the write (409 ``stale_revision``). Clients before object versions
  send this; they keep this behaviour.
- ``"v<N>"``: a **version** N of what the write changes: the object's own ``version``, or any plan
  revision the client has read the object at (every read's ``ETag``). The write is refused (409
  ``edit_conflict``, with the object as it is now) only if one of the objects it changes was changed
  after N. Changes to other objects never refuse it.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from ..errors import ConflictError, EditConflict, InputError, RevisionRequired
from ..storage import plans as store
from .status import after_edit

TAG = r'^(W/)?"?(v?)([0-9]+)"?$'  # ASCII digits only: str.isdigit() also passes "²", which int() refuses


@dataclass(frozen=True)
class Basis:
    """``number`` is a plan revision; ``whole_plan``: the bare form, checked against the whole plan.

    Examples
    --------
    >>> Basis.parse('"v12"'), Basis.parse('"12"').whole_plan
    (Basis(number=12, whole_plan=False), True)
    """

    number: int
    whole_plan: bool

    @classmethod
    def parse(cls, tag: str) -> Basis:
        match = re.match(TAG, tag.strip())
        if match is None:
            raise InputError(f'If-Match must be "<revision>" or "v<version>", got {tag[:40]!r}', field="If-Match")
        return cls(int(match[3]), whole_plan=not match[2])


def combined(header: Basis | None, body_revision: int | None) -> Basis | None:
    """The header, or the body's ``revision`` (a plan revision); both, naming different numbers, is a 422."""
    if header is not None and body_revision is not None and header.number != body_revision:
        raise InputError("If-Match and the body's revision disagree", field="revision")
    return header if header is not None else None if body_revision is None else Basis(body_revision, True)


def required(basis: Basis | None) -> Basis:
    """A change to existing state must say what it is based on (428 otherwise)."""
    if basis is None:
        raise RevisionRequired('send the version this change is based on (If-Match: "v<version>", '
                               "or the plan revision as If-Match or 'revision')", field="revision")
    return basis


def advance(db, plan, basis: Basis | None, author: str = "") -> int:
    """Lock the plan and raise its revision by one; the new revision is each changed object's version.

    A plan-revision basis must be the current revision. A version basis cannot be newer than the plan
    (it names nothing this plan has been: e.g. a deleted plan whose id was given again). An approved
    (or sent) plan becomes a draft again, logged as ``author``'s (plans/status.py).
    """
    store.bump_revision(db, plan, basis.number if basis is not None and basis.whole_plan else None)
    before = plan.revision - 1
    if basis is not None and not basis.whole_plan and basis.number > before:
        raise ConflictError(f"version {basis.number} is newer than the plan, which is at revision {before}",
                            current_revision=before)
    after_edit(db, plan, author)  # the row is locked now: no approval can slip in between
    return plan.revision


def unchanged(db, plan, basis: Basis | None, what: str, version: int | None, current) -> None:
    """Refuse (409 ``edit_conflict``) a version-based write to ``what`` if it changed after the basis.

    ``version`` is the object's version as locked by :func:`advance` (None: it no longer exists);
    ``current()`` gives its JSON form for the answer.
    """
    if basis is None or basis.whole_plan or (version is not None and version <= basis.number):
        return
    event = store.event_at(db, plan.id, version) if version is not None else None
    by = f" by {event.author}" if event is not None and event.author else ""
    raise EditConflict(f"the {what} changed{by} at revision {version}, after version {basis.number}",
                       current_revision=plan.revision - 1, what=what, current=current(),
                       current_version=version, changed_by=event.author if event is not None else None,
                       changed_at=event.created_at.isoformat() if event is not None else None)
