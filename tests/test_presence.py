"""Presence over the plan's event socket (``?presence=1``; docs/design.md §8.5): who is on the plan with
their role, their pointer, what they select and drag, on SQLite and across two server processes on one
PostgreSQL. Never stored, and never sent to a socket that did not ask for it."""
import json

import pytest
from websockets.sync.client import connect

from server import server_pair, user_on
from wits.api.presence import JobChanged, PresenceAll, PresenceChanged, PresenceLeft, SimulationReady


@pytest.fixture(scope="module", params=["sqlite", "postgresql: two processes"])
def servers(request):
    return server_pair(request)


def token_for(server, name, role):
    with server.client() as admin:
        user_on(admin, name, role, "a long enough password")
        r = admin.post(f"/api/users/{name}/tokens", json={"name": "presence tests"})
        assert r.status_code == 201, r.text
        return r.json()["token"]


@pytest.fixture(scope="module")
def setup(servers):
    with servers[0].client() as admin:
        terrain = admin.get("/api/terrains").json()[0]["id"]
        plan = admin.post("/api/plans", json={"name": "presence.plan", "terrain_id": terrain}).json()
        tokens = {name: token_for(servers[0], name, role) for name, role in (("pia", "scientist"), ("raf", "viewer"))}
        admin.put(f"/api/plans/{plan['id']}/members/raf", json={"role": "planner"})  # his role here is planner
    return plan["id"], tokens


def socket(server, plan_id, token, query="?presence=1"):
    url = server.url.replace("http", "ws") + f"/api/plans/{plan_id}/events{query}"
    return connect(url, additional_headers={"Authorization": f"Bearer {token}"}, open_timeout=10)


MODELS = {"presence_all": PresenceAll, "presence": PresenceChanged, "presence_left": PresenceLeft,
          "job": JobChanged, "simulation_ready": SimulationReady}


def next_message(ws, match, timeout=10.0):
    """The next message ``match`` accepts (others, e.g. presence of someone else, are skipped); every
    presence message is one of the documented models (the schema components the web app's types are)."""
    while True:
        message = json.loads(ws.recv(timeout=timeout))
        if "type" in message:
            MODELS[message["type"]].model_validate(message)
        if match(message):
            return message


def member_of(message, user):
    """``user``'s member in a presence message (a list of everyone, or one member), if it names them."""
    members = message.get("members", [message["member"]] if message.get("type") == "presence" else [])
    return next((m for m in members if m["user"] == user), None)


def test_colleagues_see_who_is_here_where_they_point_and_what_they_drag(servers, setup):
    plan_id, tokens = setup
    with socket(servers[1], plan_id, tokens["raf"]) as watcher, \
            socket(servers[0], plan_id, tokens["pia"]) as pia, socket(servers[1], plan_id, tokens["raf"]) as raf:
        hello = next_message(pia, lambda m: m.get("type") == "presence_all")
        pia_id = hello["you"]
        # Raf joined after Pia: she is among those his first message lists, or (another process) his
        # process hears of her by NOTIFY, having asked on his join.
        joined = member_of(next_message(raf, lambda m: member_of(m, "pia")), "pia")
        assert joined["id"] == pia_id and joined["role"] == "scientist"
        seen = next_message(pia, lambda m: m.get("type") == "presence" and m["member"]["user"] == "raf")
        assert seen["member"]["role"] == "planner"  # his role on this plan, not his global one

        pia.send(json.dumps({"type": "presence", "pointer": [40.123, 60.5], "selected": {"kind": "hazard", "id": 7}}))
        moved = next_message(raf, lambda m: m.get("type") == "presence" and m["member"]["pointer"] is not None)
        assert moved["member"]["pointer"] == [40.12, 60.5] and moved["member"]["selected"] == {"kind": "hazard", "id": 7}
        pia.send(json.dumps({"type": "presence", "pointer": [41, 61],
                             "dragging": {"kind": "waypoint", "id": 1, "waypoints": [[5, 5], [41, 61], [90, 20]]}}))
        draft = next_message(raf, lambda m: m.get("type") == "presence" and m["member"]["dragging"] is not None)
        assert draft["member"]["dragging"]["waypoints"] == [[5, 5], [41, 61], [90, 20]]
        for bad in ("not json", json.dumps({"type": "presence", "pointer": ["x", 1]}),
                    json.dumps({"type": "presence", "dragging": {"kind": "waypoint", "id": 1,
                                                                 "waypoints": [[0, 0]] * 500}})):
            pia.send(bad)  # ignored: neither an error nor a change
        pia.send(json.dumps({"type": "presence", "pointer": None}))
        last = next_message(raf, lambda m: m.get("type") == "presence" and m["member"]["user"] == "pia")
        assert last["member"]["pointer"] is None and last["member"]["dragging"] is None
        pia.close()
        # Her leave reaches the other process by NOTIFY: a socket there that stayed hears it (in its time)...
        next_message(watcher, lambda m: m.get("type") == "presence_left" and m["id"] == pia_id)
        # ...and from then on a join there shows only who is still here.
        with socket(servers[1], plan_id, tokens["raf"]) as again:
            members = next_message(again, lambda m: m.get("type") == "presence_all")["members"]
            assert "pia" not in {m["user"] for m in members}


def test_a_socket_without_presence_gets_events_only_and_presence_is_not_stored(servers, setup):
    plan_id, tokens = setup
    with socket(servers[0], plan_id, tokens["pia"], query="") as script, socket(servers[0], plan_id, tokens["raf"]):
        with servers[0].client() as admin:
            admin.post(f"/api/plans/{plan_id}/hazards", json={"x": 30, "y": 30, "radius": 1}).raise_for_status()
            message = json.loads(script.recv(timeout=10))
            assert "type" not in message and message["kind"] == "hazard_added"
            revision = admin.get(f"/api/plans/{plan_id}").json()["revision"]
            before = [e["kind"] for e in _log(servers[0], plan_id, tokens["pia"], revision)]
    assert "presence" not in " ".join(before)


def _log(server, plan_id, token, count):
    with socket(server, plan_id, token, query="?after=0") as ws:
        return [json.loads(ws.recv(timeout=10)) for _ in range(count)]


def test_a_web_app_socket_on_another_process_gets_the_new_simulation_made_there(servers, setup):
    """A change written through one process is made ready on the process whose web-app socket follows
    the plan (NOTIFY on PostgreSQL): its followers' reads are sent from the cache."""
    plan_id, tokens = setup
    writer, follower = servers[0], servers[1]
    with socket(follower, plan_id, tokens["pia"]) as ws, writer.client() as admin:
        next_message(ws, lambda m: m.get("type") == "presence_all")
        admin.post(f"/api/plans/{plan_id}/hazards", json={"x": 30, "y": 40, "radius": 1}).raise_for_status()
        event = next_message(ws, lambda m: m.get("kind") == "hazard_added")
        # made in the background on the follower's process, which tells its socket so
        next_message(ws, lambda m: m.get("type") == "simulation_ready" and m["revision"] == event["revision"], timeout=60)
        with follower.client() as reader:
            r = reader.get(f"/api/plans/{plan_id}/simulation")
    assert r.headers["x-cache"] == "hit" and r.json()["revision"] == event["revision"]


FORKED_NAMES = """
import asyncio, os
from wits.api.presence import Presence

async def member():  # the id a socket's member gets: the process's name, then a number
    member_id, _ = Presence().join(1, "ann", "viewer", asyncio.Event())
    return member_id.rsplit("-", 1)[0]

read, write = os.pipe()
if os.fork() == 0:
    os.write(write, asyncio.run(member()).encode())
    os._exit(0)
os.wait()
print("same" if os.read(read, 100).decode() == asyncio.run(member()) else "different")
"""


def test_processes_forked_after_the_import_name_their_members_apart():
    """Two processes forked from one that imported wits (gunicorn's --preload, the tests' fork server) on
    one PostgreSQL: each must take the other's notes for a colleague's, not for its own echoes."""
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", FORKED_NAMES], capture_output=True, text=True, timeout=60)
    assert out.stdout.strip() == "different", out.stdout + out.stderr
