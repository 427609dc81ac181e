"""Simulated wits users for bench_load.py: each one keeps a plan's event stream open and loops over a
weighted mix of what a scientist does (open the plan, edit hazards, edit waypoints, run a simulation).

Writes name the version of what they change (``BASIS="version"``, as the web app does: a hazard's
version from the answer that wrote it, the waypoints' from the plan state, the answers and the waypoints
events on the stream), or, with ``BASIS="revision"``, the plan revision the user knows (clients before
object versions). A 409 is a conflict, not an error: the user takes the current version (or revision)
from it and tries again, as a user keeping their edit would. A user edits and deletes only hazards it
created, so a 404 can only be a fault; and with versions, a conflict on one of its own hazards, or one
whose object had not changed (``current_version`` not newer than the version sent), is a false one.
"""
from __future__ import annotations

import asyncio
import collections
import json
import os
import random
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone

import httpx
from wits.plans.columnar import MEDIA_TYPE, read_arrow
from websockets.asyncio.client import connect

ARROW = {"Accept": MEDIA_TYPE}
MIX = {"open plan": 0.30, "edit hazard": 0.35, "edit waypoints": 0.15, "simulate": 0.20}
MAX_TRIES = 50
BASIS = os.environ.get("WITS_LOAD_BASIS", "version")  # or "revision": the whole-plan rule of older clients


class Failure(Exception):
    """A non-2xx answer other than a conflict."""


@dataclass
class Stats:
    latencies: dict = field(default_factory=lambda: collections.defaultdict(list))
    errors: collections.Counter = field(default_factory=collections.Counter)
    conflicts: collections.Counter = field(default_factory=collections.Counter)
    false_conflicts: collections.Counter = field(default_factory=collections.Counter)  # not the same object
    acked: collections.Counter = field(default_factory=collections.Counter)  # acknowledged writes per operation
    requests: int = 0
    request_latencies: dict = field(default_factory=lambda: collections.defaultdict(list))  # per HTTP call
    samples: list = field(default_factory=list)  # the first few error messages, to print

    def error(self, op: str, message: str) -> None:
        self.errors[op] += 1
        if len(self.samples) < 5:
            self.samples.append(f"{op}: {message}")


@dataclass
class Target:
    """The plan a user works on: its id, terrain and the route its waypoints edits vary."""
    plan_id: int
    terrain_id: int
    route: list


def perturbed(route, rng, spread=3.0):
    """The route with its inner waypoints moved up to ``spread`` metres (a waypoint drag)."""
    inner = [{"x": x + rng.uniform(-spread, spread), "y": y + rng.uniform(-spread, spread)} for x, y in route[1:-1]]
    return [{"x": route[0][0], "y": route[0][1]}, *inner, {"x": route[-1][0], "y": route[-1][1]}]


class User:
    def __init__(self, name, base_url, token, target: Target, stats: Stats, seed: int):
        self.name, self.base_url, self.target, self.stats = name, base_url, target, stats
        self.headers = {"Authorization": f"Bearer {token}"}
        self.rng = random.Random(seed)
        self.revision = 0
        self.versions: dict[int, int] = {}   # this user's hazards: id -> version
        self.waypoints_version = 0
        self.op = ""                          # the operation under way (its requests are timed under it)
        self.mine: list[int] = []             # ids of the hazards this user created and still has
        self.hazards: list[dict] = []         # the plan's hazards as last read (sent with a simulation)
        self.events = 0
        self.acked = 0                        # writes the server acknowledged (each must come back as an event)
        self.event_lags: list[float] = []     # write committed (server clock) -> event here (same host)
        self.ops = {"open plan": self.open_plan, "edit hazard": self.edit_hazard,
                    "edit waypoints": self.edit_waypoints, "simulate": self.simulate}

    # -- the event stream -------------------------------------------------------------------------
    async def stream(self, opened: asyncio.Event, stop: asyncio.Event) -> None:
        url = self.base_url.replace("http", "ws") + f"/api/plans/{self.target.plan_id}/events"
        try:
            async with connect(url, additional_headers=self.headers, open_timeout=30, max_size=None) as ws:
                opened.set()
                while not stop.is_set():
                    try:
                        message = await asyncio.wait_for(ws.recv(), timeout=0.5)
                    except TimeoutError:
                        continue
                    event = json.loads(message)
                    self.events += 1
                    self.revision = max(self.revision, event["revision"])
                    if event["kind"] == "waypoints_set":
                        self.waypoints_version = max(self.waypoints_version, event["revision"])
                    created = datetime.fromisoformat(event["created_at"])
                    created = created if created.tzinfo else created.replace(tzinfo=timezone.utc)
                    self.event_lags.append(time.time() - created.timestamp())
        except Exception as exc:  # noqa: BLE001 - a dropped stream is an error of the run
            self.stats.error("events", f"{type(exc).__name__}: {exc}")
            opened.set()

    # -- the loop ---------------------------------------------------------------------------------
    def client(self, ssl_context=None) -> httpx.AsyncClient:
        """This user's HTTP client. Made before the clock starts: making one costs ~40 ms of CPU (its TLS
        context, even for http), and 50 made at once would stall the generator's loop for seconds, timed
        as the server's latency. ``ssl_context``: one shared by every user."""
        limits = httpx.Limits(max_connections=4, max_keepalive_connections=4)
        return httpx.AsyncClient(base_url=self.base_url, headers=self.headers, timeout=60, limits=limits,
                                 verify=ssl_context if ssl_context is not None else True)

    async def run(self, deadline: float, think_s: float, mix=MIX, http: httpx.AsyncClient | None = None) -> None:
        async with (http if http is not None else self.client()) as http:
            if think_s:  # people arrive over a think time, not all in the same millisecond (that burst: bench_ops)
                await asyncio.sleep(self.rng.uniform(0, 2 * think_s))
            await self.timed("open plan", http)
            while time.monotonic() < deadline:
                op = self.rng.choices(list(mix), weights=list(mix.values()))[0]
                await self.timed(op, http)
                if think_s:
                    await asyncio.sleep(self.rng.uniform(0, 2 * think_s))

    async def timed(self, op: str, http) -> None:
        self.op = op
        t0 = time.perf_counter()
        try:
            await self.ops[op](http)
        except Exception as exc:  # noqa: BLE001 - every failure counts, whatever it is
            self.stats.error(op, f"{type(exc).__name__}: {exc}"[:300])
            return
        self.stats.latencies[op].append(time.perf_counter() - t0)

    async def call(self, http, method, url, **kwargs) -> httpx.Response:
        self.stats.requests += 1
        t0 = time.perf_counter()
        r = await http.request(method, url, **kwargs)
        self.stats.request_latencies[self.op].append(time.perf_counter() - t0)
        if r.status_code >= 300 and r.status_code != 409:
            raise Failure(f"{method} {url} -> {r.status_code} {r.text[:200]}")
        return r

    # -- operations -------------------------------------------------------------------------------
    async def open_plan(self, http) -> None:
        """As the web app opens a plan: one request for the plan, its hazards, waypoints and simulation,
        the columns as an Arrow stream (read with pyarrow, as the app reads them with apache-arrow)."""
        r = await self.call(http, "GET", f"/api/plans/{self.target.plan_id}/state", headers=ARROW)
        state, _path, _columns = read_arrow(r.content)
        self.revision = max(self.revision, state["revision"])
        self.waypoints_version = max(self.waypoints_version, state["plan"]["waypoints_version"])
        self.hazards = state["hazards"]

    async def write(self, http, op, method, url, body=None, version=None) -> dict:
        """One change, based on ``version`` of what it changes (None: a creation, which needs none) or on
        the newest revision known; a conflict retries on the current version (or revision)."""
        for _ in range(MAX_TRIES):
            if BASIS == "revision":
                headers = {"If-Match": f'"{self.revision}"'}
            else:
                headers = {} if version is None else {"If-Match": f'"v{version}"'}
            r = await self.call(http, method, url, json=body, headers=headers)
            if r.status_code != 409:
                answer = r.json()
                self.acked += 1
                self.stats.acked[op] += 1
                self.revision = max(self.revision, answer["revision"])
                return answer
            self.stats.conflicts[op] += 1
            error = r.json()["error"]
            self.revision = max(self.revision, error["current_revision"])
            if BASIS != "revision":
                true = error["code"] == "edit_conflict" and (error.get("current_version") or 0) > (version or 0)
                if not true or "/hazards/" in url:  # nobody else touches this user's hazards
                    self.stats.false_conflicts[op] += 1
                version = error.get("current_version") or error["current_revision"]
        raise Failure(f"{method} {url}: still in conflict after {MAX_TRIES} tries")

    async def edit_hazard(self, http) -> None:
        base = f"/api/plans/{self.target.plan_id}/hazards"
        rng = self.rng
        roll = rng.random()
        if not self.mine or (len(self.mine) < 6 and roll < 0.4):
            body = {"x": rng.uniform(5, 95), "y": rng.uniform(5, 95), "radius": rng.uniform(0.3, 1.5),
                    "comment": f"{self.name} rock"}
            hazard = (await self.write(http, "edit hazard", "POST", base, body))["hazard"]
            self.mine.append(hazard["id"])
            self.versions[hazard["id"]] = hazard["version"]
        elif len(self.mine) >= 6 or roll < 0.6:
            hid = self.mine.pop(rng.randrange(len(self.mine)))
            await self.write(http, "edit hazard", "DELETE", f"{base}/{hid}", version=self.versions.pop(hid))
        else:
            hid = rng.choice(self.mine)
            body = {"x": rng.uniform(5, 95), "y": rng.uniform(5, 95), "radius": rng.uniform(0.3, 1.5),
                    "comment": f"{self.name} rock, moved"}
            answer = await self.write(http, "edit hazard", "PUT", f"{base}/{hid}", body, version=self.versions[hid])
            self.versions[hid] = answer["hazard"]["version"]

    async def edit_waypoints(self, http) -> None:
        answer = await self.write(http, "edit waypoints", "PUT", f"/api/plans/{self.target.plan_id}/waypoints",
                                  {"waypoints": perturbed(self.target.route, self.rng)},
                                  version=self.waypoints_version)
        self.waypoints_version = max(self.waypoints_version, answer["revision"])

    async def simulate(self, http) -> None:
        hazards = [{k: h[k] for k in ("x", "y", "radius")} for h in self.hazards]
        body = {"terrain_id": self.target.terrain_id, "waypoints": perturbed(self.target.route, self.rng),
                "hazards": hazards, "step": 0.05}
        await self.call(http, "POST", "/api/simulate", json=body, headers=ARROW)  # as the app asks for it
