"""Browser sessions: HttpOnly SameSite cookie, CSRF token on every change, logout; sockets by cookie."""
import json

import httpx
import pytest
from websockets.exceptions import ConnectionClosedError
from websockets.sync.client import connect

from server import shared_server


@pytest.fixture(scope="module")
def server(request):
    s = shared_server(request)
    with s.client() as admin:
        r = admin.post("/api/users", json={"username": "auth.ana", "password": "a good long password", "role": "scientist"})
        assert r.status_code == 201, r.text
    return s


def test_login_sets_a_safe_cookie_and_writes_need_the_csrf_token(server):
    with httpx.Client(base_url=server.url) as browser:
        bad = browser.post("/api/auth/login", json={"username": "auth.ana", "password": "nope"})
        assert bad.status_code == 401 and bad.json()["error"]["field"] == "password"
        assert browser.post("/api/auth/login", json={"username": "nobody", "password": "x"}).status_code == 401
        r = browser.post("/api/auth/login", json={"username": "auth.ana", "password": "a good long password"})
        assert r.status_code == 200
        cookie = r.headers["set-cookie"].lower()
        assert "httponly" in cookie and "samesite=strict" in cookie and "path=/" in cookie
        csrf = r.json()["csrf_token"]
        plan = browser.get("/api/plans").json()[0]
        assert browser.get("/api/auth/session").json() == {"username": "auth.ana", "role": "scientist",
                                                           "csrf_token": csrf}
        hazard = {"x": 30, "y": 30, "radius": 1}
        no_csrf = browser.post(f"/api/plans/{plan['id']}/hazards", json=hazard)
        assert no_csrf.status_code == 403 and no_csrf.json()["error"]["field"] == "X-CSRF-Token"
        wrong = browser.post(f"/api/plans/{plan['id']}/hazards", json=hazard, headers={"X-CSRF-Token": "guess"})
        assert wrong.status_code == 403
        ok = browser.post(f"/api/plans/{plan['id']}/hazards", json=hazard, headers={"X-CSRF-Token": csrf})
        assert ok.status_code == 201 and ok.json()["hazard"]["author"] == "auth.ana"
        session_cookie = browser.cookies.get("wits_session")
        assert browser.post("/api/auth/logout").status_code == 200
        assert browser.get("/api/plans").status_code == 401
    with httpx.Client(base_url=server.url, cookies={"wits_session": session_cookie}) as replay:
        assert replay.get("/api/plans").status_code == 401  # the old cookie is dead


def test_a_socket_by_cookie_needs_this_origin(server):
    with httpx.Client(base_url=server.url) as browser:
        browser.post("/api/auth/login", json={"username": "auth.ana", "password": "a good long password"})
        cookie = f"wits_session={browser.cookies.get('wits_session')}"
        plan = browser.get("/api/plans").json()[0]
    url = server.url.replace("http", "ws") + f"/api/plans/{plan['id']}/events"
    host = server.url.split("://")[1]
    with connect(url, additional_headers={"Cookie": cookie}, origin=f"http://{host}") as ws:
        with server.client() as admin:
            admin.post(f"/api/plans/{plan['id']}/hazards", json={"x": 40, "y": 40, "radius": 1, "comment": "c"})
        assert json.loads(ws.recv(timeout=3))["kind"] == "hazard_added"
    with connect(url, additional_headers={"Cookie": cookie}, origin="http://evil.example") as ws:
        with pytest.raises(ConnectionClosedError) as closed:
            ws.recv(timeout=5)
    assert (closed.value.rcvd.code, closed.value.rcvd.reason) == (4401, "authentication required")


def _closed_with(url, **kwargs):
    with connect(url, open_timeout=10, **kwargs) as ws:
        with pytest.raises(ConnectionClosedError) as closed:
            ws.recv(timeout=5)
    return closed.value.rcvd.code, closed.value.rcvd.reason


def test_a_socket_never_takes_a_token_in_the_url_and_says_why_it_refuses(server):
    """URLs end up in proxy logs: a token there is refused even when it is valid; the header and the
    subprotocol work, and each refusal's close code is 4000 + the HTTP status (docs/design.md §8.5)."""
    base = server.url.replace("http", "ws")
    with server.client() as admin:
        plan = admin.get("/api/plans").json()[0]
    url = f"{base}/api/plans/{plan['id']}/events"
    code, reason = _closed_with(f"{url}?token={server.token}")
    assert code == 4401 and "token in the URL" in reason
    assert _closed_with(url) == (4401, "authentication required")
    assert _closed_with(url, additional_headers={"Authorization": "Bearer not-a-token"})[0] == 4401
    code, reason = _closed_with(f"{base}/api/plans/999999/events",
                                additional_headers={"Authorization": f"Bearer {server.token}"})
    assert code == 4404 and "999999" in reason
    with connect(url, subprotocols=["wits", f"bearer.{server.token}"], open_timeout=10) as ws:
        assert ws.subprotocol == "wits"
        with server.client() as admin:
            admin.post(f"/api/plans/{plan['id']}/hazards", json={"x": 41, "y": 41, "radius": 1, "comment": "sub"})
        assert json.loads(ws.recv(timeout=5))["kind"] == "hazard_added"
