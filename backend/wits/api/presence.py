"""Who is on a plan now, where their pointer is and what they select or drag (docs/design.md §8.5).

Presence travels over the plan's event socket (``?presence=1``) and is never stored: each process
keeps its own sockets' members and hears the other processes' over PostgreSQL ``NOTIFY`` (on SQLite,
one process, it stays in the process). A member unheard of for ``EXPIRES_S`` is gone (a browser
sends its state again every ``HEARTBEAT_S``, so a member of a process that died disappears).
"""
from __future__ import annotations

import asyncio
import itertools
import json
import math
import os
import threading
import time
from collections import defaultdict, deque
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

EXPIRES_S = 90.0
HEARTBEAT_S = 30.0
MAX_DRAFT = 200  # waypoints of a draft path: a NOTIFY payload is at most 8000 bytes


class Selected(BaseModel):
    model_config = ConfigDict(extra="forbid")
    kind: Literal["hazard", "waypoint"]
    id: int = Field(ge=0, le=2**31)


class Dragging(Selected):
    waypoints: list[tuple[float, float]] | None = Field(None, max_length=MAX_DRAFT,
                                                        description="the draft path while the route is dragged")

    @field_validator("waypoints")
    @classmethod
    def _finite(cls, value):
        if value is not None and not all(math.isfinite(c) and abs(c) < 1e9 for point in value for c in point):
            raise ValueError("waypoints must be finite")
        return None if value is None else [(round(x, 2), round(y, 2)) for x, y in value]


class PresenceIn(BaseModel):
    """What a browser says of itself: ``{"type": "presence", "pointer": [x, y] | null, "selected", "dragging"}``."""

    model_config = ConfigDict(extra="forbid")
    type: Literal["presence"]
    pointer: tuple[float, float] | None = None
    selected: Selected | None = None
    dragging: Dragging | None = None

    @field_validator("pointer")
    @classmethod
    def _pointer(cls, value):
        if value is not None and not all(math.isfinite(c) and abs(c) < 1e9 for c in value):
            raise ValueError("pointer must be finite")
        return None if value is None else (round(value[0], 2), round(value[1], 2))


class PresenceMember(BaseModel):
    """Someone on the plan: their socket's ``id``, name, role on the plan, pointer, selection and drag."""

    id: str
    user: str
    role: str
    pointer: tuple[float, float] | None = Field(description="where they point on the overhead view (plan frame, m)")
    selected: Selected | None
    dragging: Dragging | None
    at: float = Field(description="when their server last heard of them (Unix seconds)")


class PresenceAll(BaseModel):
    """The socket's first presence message: who is on the plan, and which member is this socket (``you``)."""

    type: Literal["presence_all"]
    you: str
    members: list[PresenceMember]


class PresenceChanged(BaseModel):
    """One member came, or pointed, selected or dragged something."""

    type: Literal["presence"]
    member: PresenceMember


class PresenceLeft(BaseModel):
    """A member went (closed the plan, or was not heard of for EXPIRES_S)."""

    type: Literal["presence_left"]
    id: str


class JobChanged(BaseModel):
    """A job of the plan started, progressed or ended (a ``JobOut``): sent to the plan's presence sockets."""

    type: Literal["job"]
    job: dict


class SimulationReady(BaseModel):
    """The plan's simulation at ``revision`` is made on this process (api/warming.py): a read of it is
    now sent from the cache. Sent after a change to the presence sockets that follow the plan here."""

    type: Literal["simulation_ready"]
    revision: int


MESSAGES = (PresenceIn, PresenceAll, PresenceChanged, PresenceLeft, JobChanged,
            SimulationReady)  # documented as schema components


def parse(text: str) -> dict | None:
    """A client's presence message as the member state it sets, or None if it is not one."""
    try:
        state = PresenceIn.model_validate_json(text)
    except ValidationError:
        return None
    return state.model_dump(mode="json", exclude={"type"})


class Presence:
    """The members of every plan this process has sockets for, and the outboxes of those sockets.

    ``publish(message)`` (optional) sends a change to the other processes; :meth:`heard` takes theirs.
    """

    def __init__(self, publish=None):
        # Names this process's members across processes. Made here, not at import: a process forked
        # after the import (gunicorn's --preload, the tests' fork server) would share its parent's name,
        # and take a sibling's notes for its own echoes.
        self.process = f"{os.getpid():x}{os.urandom(2).hex()}"
        self._numbers = itertools.count(1)
        self._publish = publish
        self._members: dict[int, dict[str, dict]] = defaultdict(dict)
        self._outboxes: dict[int, dict[str, tuple[deque, asyncio.Event]]] = defaultdict(dict)
        self._lock = threading.Lock()
        self._loop: asyncio.AbstractEventLoop | None = None

    def followed_here(self, plan_id: int) -> bool:
        """Whether a web-app socket (``?presence=1``) of this process is on the plan."""
        with self._lock:
            return bool(self._outboxes.get(plan_id))

    def job_changed(self, plan_id: int, job: dict) -> None:
        """A job of the plan started, progressed or ended (from a runner's thread): tell the plan's
        sockets ``{"type": "job", "job"}``, and the other processes."""
        if self._loop is not None:
            self._loop.call_soon_threadsafe(self._send_job, plan_id, job)
        if self._publish:
            self._publish(json.dumps({"plan_id": plan_id, "job": job, "from": self.process}))

    def simulation_ready(self, plan_id: int, revision: int) -> None:
        """The plan's simulation at ``revision`` is cached here (from the warming thread): tell the plan's
        sockets on this process (each process makes its own)."""
        if self._loop is not None:
            self._loop.call_soon_threadsafe(self._send_locked, plan_id,
                                            {"type": "simulation_ready", "revision": revision})

    def _send_job(self, plan_id: int, job: dict) -> None:
        self._send_locked(plan_id, {"type": "job", "job": job})

    def _send_locked(self, plan_id: int, message: dict) -> None:
        with self._lock:
            self._send(plan_id, message)

    def publish_to(self, publish) -> None:
        """Send this process's changes to the others with ``publish(payload)`` (PostgreSQL NOTIFY)."""
        self._publish = publish

    def join(self, plan_id: int, user: str, role: str, wake: asyncio.Event) -> tuple[str, deque]:
        """A socket's member on the plan: its id and the outbox its messages arrive in (first: everyone now)."""
        self._loop = asyncio.get_running_loop()
        member_id = f"{self.process}-{next(self._numbers)}"
        member = {"id": member_id, "user": user, "role": role, "pointer": None, "selected": None, "dragging": None,
                  "at": time.time()}
        outbox: deque = deque()
        with self._lock:
            self._expire(plan_id)
            self._outboxes[plan_id][member_id] = (outbox, wake)
            outbox.append({"type": "presence_all", "you": member_id, "members": list(self._members[plan_id].values())})
        self._change(plan_id, member, publish=True)
        if self._publish:  # the other processes say who of theirs is on the plan (they may not know of us)
            self._publish(json.dumps({"plan_id": plan_id, "hello": True}))
        return member_id, outbox

    def update(self, plan_id: int, member_id: str, state: dict) -> None:
        with self._lock:
            self._expire(plan_id)
            member = self._members[plan_id].get(member_id)
        if member is not None:
            self._change(plan_id, {**member, **state, "at": time.time()}, publish=True)

    def leave(self, plan_id: int, member_id: str) -> None:
        with self._lock:
            self._outboxes[plan_id].pop(member_id, None)
        self._gone(plan_id, member_id, publish=True)

    def heard(self, payload: str) -> None:
        """Another process's change (called from the listener's thread)."""
        try:
            note = json.loads(payload)
            plan_id, member = int(note["plan_id"]), note.get("member")
            gone = note.get("gone")
        except (ValueError, KeyError, TypeError):
            return
        if "job" in note:
            if note.get("from") != self.process and self._loop is not None:
                self._loop.call_soon_threadsafe(self._send_job, plan_id, note["job"])
            return
        if note.get("hello") and self._loop is not None:
            self._loop.call_soon_threadsafe(self._announce, plan_id)
            return
        if str((member or {}).get("id", gone or "")).startswith(self.process + "-") or self._loop is None:
            return  # our own, already applied
        if member is not None:
            member["at"] = time.time()
            self._loop.call_soon_threadsafe(self._change, plan_id, member, False)
        elif gone:
            self._loop.call_soon_threadsafe(self._gone, plan_id, str(gone), False)

    def _announce(self, plan_id: int) -> None:
        with self._lock:
            ours = [m for m in self._members[plan_id].values() if m["id"].startswith(self.process + "-")]
        for member in ours:
            self._publish(json.dumps({"plan_id": plan_id, "member": member}))

    def _change(self, plan_id: int, member: dict, publish: bool) -> None:
        with self._lock:
            self._members[plan_id][member["id"]] = member
            self._send(plan_id, {"type": "presence", "member": member})
        if publish and self._publish:
            self._publish(json.dumps({"plan_id": plan_id, "member": member}))

    def _gone(self, plan_id: int, member_id: str, publish: bool) -> None:
        with self._lock:
            if self._members[plan_id].pop(member_id, None) is None:
                return
            self._send(plan_id, {"type": "presence_left", "id": member_id})
        if publish and self._publish:
            self._publish(json.dumps({"plan_id": plan_id, "gone": member_id}))

    def _send(self, plan_id: int, message: dict) -> None:
        for outbox, wake in self._outboxes[plan_id].values():
            outbox.append(message)
            wake.set()

    def _expire(self, plan_id: int) -> None:
        old = time.time() - EXPIRES_S
        for member_id in [m for m, member in self._members[plan_id].items() if member["at"] < old]:
            del self._members[plan_id][member_id]
            self._send(plan_id, {"type": "presence_left", "id": member_id})
