"""Open event sockets follow the account (docs/design.md §8.5): a revoked token, a disabled account, a
password change (the other sessions) and a logout close the sockets already open, with 4401 and a
reason, and a removed plan role or a lowered global role reaches an open socket's presence, on SQLite
and across two server processes on one PostgreSQL (the change made through one, the socket on the other)."""
import json
import time

import httpx
import pytest
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from server import server_pair, shared_pair

PASSWORD = "a long socket password"
LIMIT_S = 3.0  # the aim is 1 s; asserted with room for a loaded machine, and the latencies are printed
LATENCIES: list[tuple[str, str, float]] = []


@pytest.fixture(scope="module", params=["sqlite", "postgresql: two processes"])
def servers(request):
    """(the server that changes accounts, the server the sockets are on)."""
    return server_pair(request)


@pytest.fixture(scope="module")
def plan_id(servers):
    with servers[0].client() as admin:
        terrain = admin.get("/api/plans").json()[0]["terrain_id"]
        plan = admin.post("/api/plans", json={"name": "sockets follow accounts", "terrain_id": terrain}).json()
    yield plan["id"]
    print("\nsocket close and downgrade latencies:")
    for database, what, seconds in LATENCIES:
        print(f"  {database:28} {what:48} {seconds * 1000:7.1f} ms")
    LATENCIES.clear()


def user(server, name, role="scientist") -> str:
    with server.client() as admin:
        r = admin.post("/api/users", json={"username": name, "password": PASSWORD, "role": role})
        assert r.status_code == 201, r.text
    return name


def token_for(server, name) -> str:
    with server.client() as admin:
        return admin.post(f"/api/users/{name}/tokens", json={"name": "socket"}).json()["token"]


def log_in(server, name) -> tuple[str, str]:
    """A browser session of ``name``: (cookie, CSRF token)."""
    r = httpx.post(server.url + "/api/auth/login", json={"username": name, "password": PASSWORD})
    assert r.status_code == 200, r.text
    return r.cookies["wits_session"], r.json()["csrf_token"]


def socket(server, plan_id, token=None, cookie=None, presence=False):
    url = server.url.replace("http", "ws") + f"/api/plans/{plan_id}/events" + ("?presence=1" if presence else "")
    headers = ({"Authorization": f"Bearer {token}"} if token else
               {"Cookie": f"wits_session={cookie}", "Origin": server.url})
    return connect(url, additional_headers=headers, open_timeout=10)


def live(servers, plan_id, *sockets) -> None:
    """Each socket is open and gets the plan's events: a hazard added now arrives on every one."""
    with servers[0].client() as admin:
        r = admin.post(f"/api/plans/{plan_id}/hazards", json={"x": 20, "y": 20, "radius": 1})
        assert r.status_code == 201, r.text
    for ws in sockets:
        while json.loads(ws.recv(timeout=10)).get("revision") != r.json()["revision"]:
            pass


def closed(ws, since: float, timeout: float = 5.0) -> tuple[int, str, float]:
    """The close code, reason and seconds from ``since`` until the server closed ``ws`` (fails after ``timeout``)."""
    try:
        while True:
            ws.recv(timeout=max(0.01, since + timeout - time.monotonic()))
    except ConnectionClosed as exc:
        return exc.rcvd.code, exc.rcvd.reason, time.monotonic() - since
    except TimeoutError:
        pytest.fail(f"the socket was still open {timeout:g} s after the change")


def record(servers, what: str, seconds: float) -> None:
    LATENCIES.append(("sqlite" if servers[0] is servers[1] else "postgresql, across processes", what, seconds))
    assert seconds <= LIMIT_S, f"{what}: {seconds:.2f} s"


def next_message(ws, match, since: float, timeout: float = 5.0) -> dict:
    while True:
        message = json.loads(ws.recv(timeout=max(0.01, since + timeout - time.monotonic())))
        if match(message):
            return message


def role_of(name):
    """``name``'s role in a presence message (everyone there, or one member) if it names them, else None."""
    def role(message):
        members = message.get("members", [message["member"]] if message.get("type") == "presence" else [])
        return next((m["role"] for m in members if m["user"] == name), None)
    return role


def test_a_revoked_token_closes_its_sockets_on_every_process_and_only_its_own(servers, plan_id):
    first, second = servers
    name = user(first, "sock_tara")
    revoked, kept = token_for(first, name), token_for(first, name)
    with socket(first, plan_id, revoked) as here, socket(second, plan_id, revoked) as there, \
            socket(second, plan_id, kept) as other:
        live(servers, plan_id, here, there, other)
        with first.client(revoked) as tara:
            token = next(t for t in tara.get("/api/me/tokens").json() if t["prefix"] == revoked[:9])
            start = time.monotonic()
            assert tara.delete(f"/api/me/tokens/{token['id']}").status_code == 200
        elsewhere = "the other process" if first is not second else "the same process, a second socket"
        for ws, where in ((here, "the same process"), (there, elsewhere)):
            code, reason, seconds = closed(ws, start)
            assert code == 4401 and "revoked" in reason
            record(servers, f"revoked token, socket on {where}", seconds)
        live(servers, plan_id, other)  # her other token's socket stays


def test_disabling_an_account_closes_its_token_and_cookie_sockets(servers, plan_id):
    first, second = servers
    name = user(first, "sock_dora", "viewer")
    cookie, _csrf = log_in(first, name)
    with socket(second, plan_id, token_for(first, name)) as scripted, socket(second, plan_id, cookie=cookie) as browser:
        live(servers, plan_id, scripted, browser)
        with first.client() as admin:
            start = time.monotonic()
            assert admin.patch(f"/api/users/{name}", json={"disabled": True}).status_code == 200
        for ws, kind in ((scripted, "token"), (browser, "cookie")):
            code, reason, seconds = closed(ws, start)
            assert code == 4401 and "disabled" in reason
            record(servers, f"disabled account, {kind} socket", seconds)


def test_a_password_change_closes_the_other_sessions_sockets_and_a_logout_its_own(servers, plan_id):
    first, second = servers
    name = user(first, "sock_pete")
    (mine, csrf), (other, _) = log_in(first, name), log_in(first, name)
    with socket(second, plan_id, cookie=mine) as this_one, socket(second, plan_id, cookie=other) as elsewhere, \
            socket(second, plan_id, token_for(first, name)) as scripted:
        live(servers, plan_id, this_one, elsewhere, scripted)
        start = time.monotonic()
        r = httpx.post(first.url + "/api/me/password", cookies={"wits_session": mine}, headers={"X-CSRF-Token": csrf},
                       json={"current_password": PASSWORD, "new_password": PASSWORD + " changed"})
        assert r.status_code == 200 and r.json()["sessions_closed"] == 1, r.text
        code, reason, seconds = closed(elsewhere, start)
        assert code == 4401 and "session" in reason
        record(servers, "password changed, the other session's socket", seconds)
        live(servers, plan_id, this_one, scripted)  # the session that asked stays, and tokens are not touched
        start = time.monotonic()
        assert httpx.post(first.url + "/api/auth/logout", cookies={"wits_session": mine}).status_code == 200
        code, reason, seconds = closed(this_one, start)
        assert code == 4401
        record(servers, "logged out, the session's socket", seconds)
        live(servers, plan_id, scripted)


def test_a_removed_plan_role_and_a_lowered_global_role_reach_the_open_socket(servers, plan_id):
    first, second = servers
    name = user(first, "sock_lena", "scientist")
    with first.client() as admin:
        assert admin.put(f"/api/plans/{plan_id}/members/{name}", json={"role": "planner"}).status_code == 200
        with socket(second, plan_id, token_for(first, name), presence=True) as lena, \
                socket(first, plan_id, "test-admin-token", presence=True) as watcher:
            assert role_of(name)(next_message(watcher, role_of(name), time.monotonic())) == "planner"
            for change, lowered in ((lambda: admin.delete(f"/api/plans/{plan_id}/members/{name}"), "scientist"),
                                    (lambda: admin.patch(f"/api/users/{name}", json={"role": "viewer"}), "viewer")):
                start = time.monotonic()
                assert change().status_code == 200
                seen = next_message(watcher, lambda m: role_of(name)(m) == lowered, start)
                record(servers, f"role lowered to {lowered}, seen by a colleague", time.monotonic() - start)
                # Her own socket says so too, and stays open: a viewer still reads the plan.
                you = seen["member"]["id"]
                next_message(lena, lambda m: role_of(name)(m) == lowered and m.get("member", {}).get("id") == you,
                             start)
            live(servers, plan_id, lena, watcher)


def test_on_sqlite_a_socket_of_another_process_follows_within_its_check_period(request):
    """SQLite has no NOTIFY: a second process's socket finds a revoked token at its next check (1 s)."""
    servers = shared_pair(request, "sqlite")
    first, second = servers
    with first.client() as admin:
        terrain = admin.get("/api/plans").json()[0]["terrain_id"]
        plan = admin.post("/api/plans", json={"name": "two on sqlite", "terrain_id": terrain}).json()["id"]
    secret = token_for(first, user(first, "sock_sami"))
    with socket(second, plan, secret) as there:
        live(servers, plan, there)
        with first.client(secret) as sami:
            token = next(t for t in sami.get("/api/me/tokens").json() if t["prefix"] == secret[:9])
            start = time.monotonic()
            assert sami.delete(f"/api/me/tokens/{token['id']}").status_code == 200
        code, reason, seconds = closed(there, start)
        assert code == 4401 and "revoked" in reason
        print(f"\nsqlite, across processes: revoked token closed after {seconds * 1000:.1f} ms")
        assert seconds <= LIMIT_S
