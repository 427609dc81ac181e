"""Passwords in argon2id (old scrypt hashes upgraded at login), failed logins rate-limited across
processes, security headers on every response."""
import base64
import hashlib
import os
import sqlite3
import time

import httpx
import pytest
from argon2 import PasswordHasher

from server import Server

PASSWORD = "a good long password"


@pytest.fixture(scope="module")
def servers(tmp_path_factory):
    """Two server processes on one SQLite database (the rate limit must hold across them)."""
    data = tmp_path_factory.mktemp("security")
    first = Server(data)
    second = Server(data)
    with first.client() as admin:
        for name in ("ana", "bob", "carol", "dora", "old"):
            assert admin.post("/api/users", json={"username": name, "password": PASSWORD,
                                                  "role": "scientist"}).status_code == 201
    yield first, second, data
    first.stop()
    second.stop()


def browser(server, address="127.0.0.1") -> httpx.Client:
    """A client connecting from ``address`` (any 127.x.y.z reaches a loopback server on Linux)."""
    return httpx.Client(base_url=server.url, transport=httpx.HTTPTransport(local_address=address), timeout=30)


def login(client, name, password=PASSWORD):
    return client.post("/api/auth/login", json={"username": name, "password": password})


def stored_hash(data_dir, name) -> str:
    with sqlite3.connect(data_dir / "wits.db") as db:
        return db.execute("SELECT password_hash FROM users WHERE username = ?", (name,)).fetchone()[0]


def scrypt_hash(password: str, n=2**14, r=8, p=1) -> str:
    """The format wits used before argon2: scrypt$N$r$p$base64(salt)$base64(32-byte key)."""
    salt = os.urandom(16)
    key = hashlib.scrypt(password.encode(), salt=salt, n=n, r=r, p=p, dklen=32)
    return f"scrypt${n}${r}${p}${base64.b64encode(salt).decode()}${base64.b64encode(key).decode()}"


def test_new_passwords_are_stored_as_argon2id(servers):
    _, _, data = servers
    stored = stored_hash(data, "ana")
    assert stored.startswith("$argon2id$v=19$m=19456,t=2,p=1$")
    assert PasswordHasher().verify(stored, PASSWORD)  # the library itself agrees, from the hash's own params
    assert PASSWORD not in stored


def test_an_old_scrypt_hash_still_logs_in_and_is_replaced_by_argon2id(servers):
    first, second, data = servers
    with sqlite3.connect(data / "wits.db") as db:
        db.execute("UPDATE users SET password_hash = ? WHERE username = 'old'", (scrypt_hash("an old password!"),))
    with browser(first) as b:
        assert login(b, "old", "an old password?").status_code == 401
        assert stored_hash(data, "old").startswith("scrypt$")  # a failed login changes nothing
        assert login(b, "old", "an old password!").status_code == 200
    upgraded = stored_hash(data, "old")
    assert upgraded.startswith("$argon2id$") and PasswordHasher().verify(upgraded, "an old password!")
    with browser(second) as b:
        assert login(b, "old", "an old password!").status_code == 200
        assert login(b, "old", "an old password?").status_code == 401
    assert stored_hash(data, "old") == upgraded  # already current: not hashed again


def test_five_failures_for_a_name_lock_it_for_everyone_across_processes(servers):
    first, second, _ = servers
    with browser(first) as a, browser(second, "127.0.0.2") as b:
        for client in (a, a, b, a, b):  # five failures, spread over two processes and two addresses
            assert login(client, "bob", "wrong").status_code == 401
        for client in (a, b):
            r = login(client, "bob")  # even the right password waits
            assert r.status_code == 429
            assert r.json()["error"]["code"] == "rate_limited"
            assert 1 <= int(r.headers["retry-after"]) <= 60 and r.json()["error"]["retry_after"] > 0
        assert login(a, "carol").status_code == 200  # other names from the same address are not affected


def test_twenty_failures_from_an_address_lock_it_and_successes_elsewhere_reset_nothing(servers):
    first, second, _ = servers
    with browser(first, "127.0.0.3") as attacker, browser(second, "127.0.0.4") as colleague:
        for k in range(19):
            assert login(attacker, f"guess{k}", "wrong").status_code == 401
        assert login(colleague, "dora").status_code == 200  # another address's success ...
        assert login(attacker, "dora").status_code == 200  # ... or this address's own, for another name ...
        assert login(attacker, "guess19", "wrong").status_code == 401
        r = login(attacker, "dora")  # ... did not forget the 19 failures of other names
        assert r.status_code == 429 and r.json()["error"]["code"] == "rate_limited"
        assert login(colleague, "dora").status_code == 200


def test_a_success_forgets_only_its_own_failures(servers):
    first, _, _ = servers
    with browser(first, "127.0.0.5") as a, browser(first, "127.0.0.6") as b:
        for _ in range(3):
            assert login(a, "carol", "wrong").status_code == 401
        assert login(b, "carol", "wrong").status_code == 401
        assert login(b, "carol").status_code == 200  # forgets b's failure, not a's three
        assert login(b, "carol", "wrong").status_code == 401
        assert login(b, "carol", "wrong").status_code == 401  # 3 (a) + 2 (b) = 5
        assert login(a, "carol").status_code == 429


def test_wrong_current_passwords_count_as_failed_logins(servers):
    """Guessing through POST /api/me/password (a stolen session or token) is limited like logins are."""
    first, second, data = servers
    with first.client() as admin:
        assert admin.post("/api/users", json={"username": "gus", "password": PASSWORD,
                                              "role": "scientist"}).status_code == 201
    before = stored_hash(data, "gus")
    with browser(first, "127.0.0.7") as a, browser(second, "127.0.0.8") as b:
        r = login(a, "gus")
        assert r.status_code == 200
        a.headers["X-CSRF-Token"] = r.json()["csrf_token"]
        for k in range(5):
            wrong = a.post("/api/me/password", json={"current_password": f"guess {k}", "new_password": "x" * 16})
            assert wrong.status_code == 422 and wrong.json()["error"]["field"] == "current_password", wrong.text
        r = a.post("/api/me/password", json={"current_password": PASSWORD, "new_password": "x" * 16})
        assert r.status_code == 429, r.text  # even the right one waits
        assert r.json()["error"]["code"] == "rate_limited" and r.json()["error"]["field"] == "current_password"
        assert 1 <= int(r.headers["retry-after"]) <= 60
        assert login(b, "gus").status_code == 429  # the same count as logins, in every process
    assert stored_hash(data, "gus") == before  # nothing changed


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """A server with a 2 s login window and a 1 MB body limit."""
    server = Server(tmp_path_factory.mktemp("small"), WITS_LOGIN_WINDOW_S="2", WITS_MAX_UPLOAD_MB="1",
                    WITS_DEMO_PLAN="0")
    with server.client() as admin:
        admin.post("/api/users", json={"username": "eve", "password": PASSWORD, "role": "viewer"})
    yield server
    server.stop()


def test_the_lock_lifts_when_the_window_has_passed(small):
    with browser(small) as b:
        for _ in range(5):
            assert login(b, "eve", "wrong").status_code == 401
        r = login(b, "eve")
        assert r.status_code == 429 and 1 <= int(r.headers["retry-after"]) <= 2
        time.sleep(int(r.headers["retry-after"]) + 0.2)
        assert login(b, "eve").status_code == 200


HEADERS = {"x-content-type-options": "nosniff", "referrer-policy": "same-origin", "x-frame-options": "DENY"}


def assert_secure(response):
    for name, value in HEADERS.items():
        assert response.headers.get(name) == value, (response.url, name)
    policy = {d.split()[0]: d.split()[1:] for d in response.headers["content-security-policy"].split("; ")}
    assert policy["script-src"] == ["'self'"]  # no 'unsafe-inline', no 'unsafe-eval', nothing else
    assert policy["frame-ancestors"] == ["'none'"] and policy["object-src"] == ["'none'"]
    assert policy["default-src"] == ["'self'"] and "'unsafe-inline'" in policy["style-src"]
    host = response.url.netloc.decode()
    assert policy["connect-src"] == ["'self'", f"ws://{host}", f"wss://{host}"]


def test_every_kind_of_response_carries_the_security_headers(servers):
    first, _, _ = servers
    page = httpx.get(first.url + "/")
    assert page.status_code == 200 and "<script" in page.text  # the web app is served by this server
    assert_secure(page)
    script = page.text.split('src="', 1)[1].split('"', 1)[0]
    asset = httpx.get(first.url + script)
    assert asset.status_code == 200 and "javascript" in asset.headers["content-type"]
    assert_secure(asset)
    assert_secure(httpx.get(first.url + "/api/health"))
    unauthenticated = httpx.get(first.url + "/api/plans")
    assert unauthenticated.status_code == 401 and unauthenticated.json()["error"]["code"] == "unauthenticated"
    assert_secure(unauthenticated)
    with first.client() as admin:
        missing = admin.get("/api/plans/99999")
        assert missing.status_code == 404
        assert_secure(missing)
        invalid = admin.post("/api/plans", json={"name": ""})
        assert invalid.status_code == 422
        assert_secure(invalid)
        assert_secure(admin.get("/api/openapi.json"))
    for _ in range(5):
        httpx.post(first.url + "/api/auth/login", json={"username": "nobody", "password": "x"})
    limited = httpx.post(first.url + "/api/auth/login", json={"username": "nobody", "password": "x"})
    assert limited.status_code == 429
    assert_secure(limited)


def test_the_body_limits_413_carries_them_too(small):
    with small.client() as admin:
        r = admin.post("/api/terrains", data={"name": "big"}, files={"dem": ("big.tif", os.urandom(2 << 20))})
    assert r.status_code == 413 and r.json()["error"]["code"] == "too_large"
    assert_secure(r)


def test_the_docs_page_allows_its_one_inline_script_by_hash_only(servers):
    first, _, _ = servers
    with first.client() as admin:
        r = admin.get("/api/docs")
    assert r.status_code == 200 and r.headers["x-content-type-options"] == "nosniff"
    policy = {d.split()[0]: d.split()[1:] for d in r.headers["content-security-policy"].split("; ")}
    inline = r.text.split("<script>", 1)[1].split("</script>", 1)[0]
    digest = base64.b64encode(hashlib.sha256(inline.encode()).digest()).decode()
    assert policy["script-src"] == ["'self'", "https://cdn.jsdelivr.net", f"'sha256-{digest}'"]
    assert policy["frame-ancestors"] == ["'none'"]


def test_no_secret_starts_with_a_dash_so_command_lines_take_it_as_a_value():
    """A token like ``-sM_x…`` made ``wits plan import --token -sM_x…`` fail in argparse (1 in 64 tokens)."""
    from wits.accounts import new_secret
    drawn = [new_secret() for _ in range(5000)] + [new_secret(12) for _ in range(5000)]
    assert all(s[0].isalnum() for s in drawn)
    assert len({s for s in drawn}) == len(drawn)
    assert {len(new_secret()) for _ in range(100)} == {43}
