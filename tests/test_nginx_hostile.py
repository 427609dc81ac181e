"""Hostile clients through the shipped nginx template (issue 23), for real: Debian's nginx on loopback in
front of a server that trusts it (WITS_TRUSTED_PROXIES=127.0.0.1, as compose trusts its proxy).

- 30 slow JSON bodies wait at nginx (it buffers them), so /api/health answers meanwhile (before, the
  template passed bodies straight through and they took every slot of the app's request gate);
- a slow request head is closed by nginx's client_header_timeout (10 s; before, nginx's 60 s default);
- a client's own X-Forwarded-For changes nothing for the login limit (before, nginx appended to it and
  the app took the client's entry: 21 wrong passwords from "fresh" addresses, then the right one, logged in).
"""
import httpx
import pytest

from nginx import proxied_server
from slow_clients import SLOW_HEAD, SLOW_LOGIN, SlowClients, answers_within


@pytest.fixture(scope="module")
def stack(tmp_path_factory):
    yield from proxied_server(tmp_path_factory, "hostile", WITS_TRUSTED_PROXIES="127.0.0.1", WITS_DEMO_PLAN="0")


def test_slow_bodies_wait_at_the_proxy_while_health_answers(stack):
    server, proxy = stack
    slow = SlowClients(proxy.port, SLOW_LOGIN, count=30, every_s=0.5, for_s=20)
    try:
        assert slow.open_count() == 30
        assert answers_within(proxy.url + "/api/health", 10) == 200
        assert answers_within(proxy.url + "/api/plans", 10, {"Authorization": f"Bearer {server.token}"}) == 200
        assert slow.open_count() >= 25  # still trickling: held by nginx, not by the app
    finally:
        slow.stop()


def test_a_slow_head_is_closed_by_the_proxy(stack):
    _server, proxy = stack
    slow = SlowClients(proxy.port, SLOW_HEAD, count=5, every_s=0.5, for_s=40)
    try:
        assert answers_within(proxy.url + "/api/health", 10) == 200
        assert slow.all_closed_within(30), slow.closed_after  # client_header_timeout 10s; nginx's default 60 s
    finally:
        slow.stop()


def test_a_spoofed_forwarded_for_changes_nothing_for_the_login_limit(stack):
    server, proxy = stack
    with server.client() as admin:
        r = admin.post("/api/users", json={"username": "spoof.target", "password": "the right password",
                                           "role": "viewer"})
        assert r.status_code == 201, r.text
    with httpx.Client(base_url=proxy.url, timeout=30) as c:
        for i in range(21):  # other names each time: only the address limit (20) can stop them
            r = c.post("/api/auth/login", json={"username": f"guess{i}", "password": "wrong"},
                       headers={"X-Forwarded-For": f"198.51.100.{i + 1}"})
            assert r.status_code in (401, 429), r.text
        r = c.post("/api/auth/login", json={"username": "spoof.target", "password": "the right password"},
                   headers={"X-Forwarded-For": "198.51.100.200"})
        assert r.status_code == 429, r.text
        assert r.json()["error"]["code"] == "rate_limited"
