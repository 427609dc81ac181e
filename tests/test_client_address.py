"""The client address of the login limit (issue 23): X-Forwarded-For counts only from WITS_TRUSTED_PROXIES.

Before, uvicorn trusted 127.0.0.1 by default (and compose set FORWARDED_ALLOW_IPS=*), so a client on
the same host could name a fresh address for every try. Through real nginx: tests/test_nginx_hostile.py.
"""
import httpx
import pytest

from server import Server, user_on


def failures_then_login(server, forwarded_for, last_from):
    with server.client() as admin:
        user_on(admin, "addr.user", "viewer", "the right password")
    with httpx.Client(base_url=server.url, timeout=30) as c:
        for i in range(21):
            c.post("/api/auth/login", json={"username": f"nobody{i}", "password": "x"},
                   headers={"X-Forwarded-For": forwarded_for(i)})
        return c.post("/api/auth/login", json={"username": "addr.user", "password": "the right password"},
                      headers={"X-Forwarded-For": last_from, "X-Forwarded-Proto": "https"})


@pytest.fixture
def server(request, tmp_path):
    s = Server(tmp_path, WITS_DEMO_PLAN="0", **request.param)
    yield s
    s.stop()


@pytest.mark.parametrize("server", [{}], indirect=True)
def test_without_trusted_proxies_the_header_is_ignored(server):
    r = failures_then_login(server, lambda i: f"203.0.113.{i + 1}", "203.0.113.99")
    assert r.status_code == 429, r.text


@pytest.mark.parametrize("server", [{"WITS_TRUSTED_PROXIES": "127.0.0.1"}], indirect=True)
def test_from_a_trusted_proxy_the_client_is_the_last_untrusted_entry(server):
    # Every failure from one client behind the proxy; the proxy's own entry (127.0.0.1) is skipped.
    r = failures_then_login(server, lambda i: f"203.0.113.7, 127.0.0.1", "203.0.113.8")
    assert r.status_code == 200, r.text  # another client: not limited
    assert "secure" in r.headers["set-cookie"].lower()  # X-Forwarded-Proto from the proxy counts
    with httpx.Client(base_url=server.url, timeout=30) as c:
        r = c.post("/api/auth/login", json={"username": "addr.user", "password": "the right password"},
                   headers={"X-Forwarded-For": "198.51.100.1, 203.0.113.7"})  # the client's own entry first
        assert r.status_code == 429, r.text
