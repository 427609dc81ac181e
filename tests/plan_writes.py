"""Writes to one plan the way a careful client makes them: read the revision, write with it, retry on 409.

Shared by the no-lost-update and crash-durability tests. Every answer is recorded, so a test can
replay the acknowledged writes independently of the server and compare with what it stores.
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field

import httpx


@dataclass
class Ack:
    """One acknowledged (2xx) write."""

    op: str                 # "add" | "update" | "delete" | "waypoints"
    revision: int           # the revision the server answered with
    based_on: int           # the revision it was sent with
    body: dict | list | None
    hazard_id: int | None
    worker: int
    at: float = field(default_factory=time.monotonic)


@dataclass
class Log:
    acks: list[Ack] = field(default_factory=list)
    conflicts: list[dict] = field(default_factory=list)   # the 409 bodies
    unexpected: list[tuple[int, str]] = field(default_factory=list)  # any other answer: (status, text)
    attempts: int = 0
    lock: threading.Lock = field(default_factory=threading.Lock)

    def record(self, **what) -> None:
        with self.lock:
            for key, value in what.items():
                getattr(self, key).append(value)


def write(client: httpx.Client, log: Log, plan_id: int, op: str, body=None, hazard_id: int | None = None,
          worker: int = 0, max_attempts: int = 500) -> Ack | None:
    """One logical write, retried on 409 until it lands; returns its Ack (None if refused otherwise)."""
    base = f"/api/plans/{plan_id}"
    for _ in range(max_attempts):
        revision = client.get(base).json()["revision"]
        headers = {"If-Match": f'"{revision}"'}
        with log.lock:
            log.attempts += 1
        if op == "add":
            r = client.post(f"{base}/hazards", json=body, headers=headers)
        elif op == "update":
            r = client.put(f"{base}/hazards/{hazard_id}", json=body, headers=headers)
        elif op == "delete":
            r = client.delete(f"{base}/hazards/{hazard_id}", headers=headers)
        else:
            r = client.put(f"{base}/waypoints", json={"waypoints": body}, headers=headers)
        if r.status_code == 409:
            log.record(conflicts=r.json() | {"based_on": revision})
            continue
        if not r.is_success:
            log.record(unexpected=(r.status_code, r.text))
            return None
        answer = r.json()
        hid = answer["hazard"]["id"] if op == "add" else hazard_id
        ack = Ack(op, answer["revision"], revision, body, hid, worker)
        log.record(acks=ack)
        return ack
    log.record(unexpected=(0, f"{op} did not land in {max_attempts} attempts"))
    return None


def replay(acks: list[Ack]) -> tuple[dict[int, dict], list | None]:
    """The hazards (id -> body) and waypoints that the acknowledged writes, in revision order, leave."""
    hazards, waypoints = {}, None
    for ack in sorted(acks, key=lambda a: a.revision):
        if ack.op in ("add", "update"):
            hazards[ack.hazard_id] = ack.body
        elif ack.op == "delete":
            hazards.pop(ack.hazard_id)
        else:
            waypoints = ack.body
    return hazards, waypoints


def stored(client: httpx.Client, plan_id: int) -> tuple[dict[int, dict], list, int]:
    """What the server holds: hazards (id -> the fields a client sent), waypoints, revision."""
    hazards = {h["id"]: {k: h[k] for k in ("x", "y", "radius", "comment")}
               for h in client.get(f"/api/plans/{plan_id}/hazards").json()}
    waypoints = client.get(f"/api/plans/{plan_id}/waypoints").json()
    return hazards, waypoints["waypoints"], waypoints["revision"]


def new_plan(client: httpx.Client, name: str) -> tuple[int, tuple[float, float, float, float]]:
    """A fresh plan on the bootstrap's synthetic terrain; returns its id and the terrain bounds."""
    terrain = client.get("/api/terrains").json()[0]
    r = client.post("/api/plans", json={"name": name, "terrain_id": terrain["id"]})
    assert r.status_code == 201, r.text
    return r.json()["id"], tuple(terrain["info"]["bounds"])
