"""Browser sessions: HttpOnly SameSite cookie, CSRF token on every change, logout; sockets by cookie."""
import json

import httpx
import pytest
from websockets.sync.client import connect

from server import shared_server


@pytest.fixture(scope="module")
def server(request):
    s = shared_server(request)
    with s.client() as admin:
        r = admin.post("/api/users", json={"username": "ana", "password": "a good long password", "role": "scientist"})
        assert r.status_code == 201, r.text
    return s


def test_login_sets_a_safe_cookie_and_writes_need_the_csrf_token(server):
    with httpx.Client(base_url=server.url) as browser:
        bad = browser.post("/api/auth/login", json={"username": "ana", "password": "nope"})
        assert bad.status_code == 401 and bad.json()["error"]["field"] == "password"
        assert browser.post("/api/auth/login", json={"username": "nobody", "password": "x"}).status_code == 401
        r = browser.post("/api/auth/login", json={"username": "ana", "password": "a good long password"})
        assert r.status_code == 200
        cookie = r.headers["set-cookie"].lower()
        assert "httponly" in cookie and "samesite=strict" in cookie and "path=/" in cookie
        csrf = r.json()["csrf_token"]
        plan = browser.get("/api/plans").json()[0]
        assert browser.get("/api/auth/session").json() == {"username": "ana", "role": "scientist",
                                                           "csrf_token": csrf}
        hazard = {"x": 30, "y": 30, "radius": 1}
        no_csrf = browser.post(f"/api/plans/{plan['id']}/hazards", json=hazard)
        assert no_csrf.status_code == 403 and no_csrf.json()["error"]["field"] == "X-CSRF-Token"
        wrong = browser.post(f"/api/plans/{plan['id']}/hazards", json=hazard, headers={"X-CSRF-Token": "guess"})
        assert wrong.status_code == 403
        ok = browser.post(f"/api/plans/{plan['id']}/hazards", json=hazard, headers={"X-CSRF-Token": csrf})
        assert ok.status_code == 201 and ok.json()["hazard"]["author"] == "ana"
        session_cookie = browser.cookies.get("wits_session")
        assert browser.post("/api/auth/logout").status_code == 200
        assert browser.get("/api/plans").status_code == 401
    with httpx.Client(base_url=server.url, cookies={"wits_session": session_cookie}) as replay:
        assert replay.get("/api/plans").status_code == 401  # the old cookie is dead


def test_a_socket_by_cookie_needs_this_origin(server):
    with httpx.Client(base_url=server.url) as browser:
        browser.post("/api/auth/login", json={"username": "ana", "password": "a good long password"})
        cookie = f"wits_session={browser.cookies.get('wits_session')}"
        plan = browser.get("/api/plans").json()[0]
    url = server.url.replace("http", "ws") + f"/api/plans/{plan['id']}/events"
    host = server.url.split("://")[1]
    with connect(url, additional_headers={"Cookie": cookie}, origin=f"http://{host}") as ws:
        with server.client() as admin:
            admin.post(f"/api/plans/{plan['id']}/hazards", json={"x": 40, "y": 40, "radius": 1, "comment": "c"})
        assert json.loads(ws.recv(timeout=3))["kind"] == "hazard_added"
    with pytest.raises(Exception):
        with connect(url, additional_headers={"Cookie": cookie}, origin="http://evil.example") as ws:
            ws.recv(timeout=2)
