"""Accounts (docs/security.md): changing one's own password (the current one required; one's other
browser sessions closed), and an admin's users: list, global role, disable and enable, a new password.
On the worker's shared servers (SQLite and PostgreSQL), with real browser-style sessions (cookie + CSRF)."""
from contextlib import contextmanager

import httpx

from server import shared_plan_fixtures

PASSWORD = "an accounts password"


server, admin, _terrain = shared_plan_fixtures("accounts.terrain", 13)


@contextmanager
def browser(server, username, password):
    """A logged-in browser session: the cookie, and the CSRF token sent with every change."""
    with httpx.Client(base_url=server.url, timeout=30) as client:
        r = client.post("/api/auth/login", json={"username": username, "password": password})
        assert r.status_code == 200, r.text
        client.headers["X-CSRF-Token"] = r.json()["csrf_token"]
        yield client


def make_user(admin, name, role="scientist"):
    r = admin.post("/api/users", json={"username": name, "password": PASSWORD, "role": role})
    assert r.status_code == 201, r.text


def test_changing_ones_password_needs_the_current_one_and_closes_the_other_sessions(server, admin):
    make_user(admin, "acc-cy")
    with browser(server, "acc-cy", PASSWORD) as here, browser(server, "acc-cy", PASSWORD) as elsewhere:
        wrong = here.post("/api/me/password", json={"current_password": "not it", "new_password": "a new password!"})
        assert wrong.status_code == 422 and wrong.json()["error"]["field"] == "current_password", wrong.text
        short = here.post("/api/me/password", json={"current_password": PASSWORD, "new_password": "short"})
        assert short.status_code == 422 and short.json()["error"]["field"] == "new_password", short.text
        assert elsewhere.get("/api/me").status_code == 200  # nothing changed yet
        done = here.post("/api/me/password", json={"current_password": PASSWORD, "new_password": "a new password!"})
        assert done.status_code == 200 and done.json() == {"changed": True, "sessions_closed": 1}, done.text
        assert here.get("/api/me").json()["username"] == "acc-cy"  # this session stays
        assert elsewhere.get("/api/me").status_code == 401
    with httpx.Client(base_url=server.url) as c:
        assert c.post("/api/auth/login", json={"username": "acc-cy", "password": PASSWORD}).status_code == 401
        assert c.post("/api/auth/login", json={"username": "acc-cy", "password": "a new password!"}).status_code == 200


def test_an_admin_lists_changes_disables_and_resets_accounts(server, admin):
    make_user(admin, "acc-dee")
    token = admin.post("/api/users/acc-dee/tokens", json={"name": "script"}).json()["token"]
    listed = {a["username"]: a for a in admin.get("/api/users").json()}
    assert listed["acc-dee"]["role"] == "scientist" and listed["acc-dee"]["disabled"] is False
    r = admin.patch("/api/users/acc-dee", json={"role": "planner"})
    assert r.status_code == 200 and r.json()["role"] == "planner", r.text
    with browser(server, "acc-dee", PASSWORD) as session, server.client(token=token) as script:
        assert script.get("/api/me").json()["role"] == "planner"
        assert admin.patch("/api/users/acc-dee", json={"disabled": True}).json()["disabled"] is True
        assert session.get("/api/me").status_code == 401 and script.get("/api/me").status_code == 401
        admin.patch("/api/users/acc-dee", json={"disabled": False}).raise_for_status()
        assert script.get("/api/me").status_code == 200  # the token works again; the session was closed
        assert session.get("/api/me").status_code == 401
    assert admin.patch("/api/users/acc-dee", json={"password": "reset by the admin"}).status_code == 200
    with httpx.Client(base_url=server.url) as c:
        assert c.post("/api/auth/login", json={"username": "acc-dee", "password": PASSWORD}).status_code == 401
        assert c.post("/api/auth/login", json={"username": "acc-dee", "password": "reset by the admin"}).status_code == 200


def test_an_admin_cannot_lock_themselves_out_and_bad_changes_name_their_field(admin):
    for change in ({"role": "viewer"}, {"disabled": True}):
        r = admin.patch("/api/users/admin", json=change)
        assert r.status_code == 403 and r.json()["error"]["field"] == "username", r.text
    assert admin.get("/api/me").json()["role"] == "admin"
    r = admin.patch("/api/users/nobody-here", json={"role": "viewer"})
    assert r.status_code == 404 and r.json()["error"]["field"] == "username"
    for body, field in (({"role": "emperor"}, "role"), ({"password": "short"}, "password"), ({"colour": 1}, "colour")):
        r = admin.patch("/api/users/admin", json=body)
        assert r.status_code == 422 and field in r.json()["error"]["field"], r.text


def test_a_new_account_answers_201_with_its_location_which_reads_it_back(server, admin):
    r = admin.post("/api/users", json={"username": "acc-new.one", "password": PASSWORD, "role": "viewer"})
    assert r.status_code == 201, r.text
    assert r.headers["location"] == "/api/users/acc-new.one"
    read = admin.get(r.headers["location"])
    assert read.status_code == 200, read.text
    assert {k: read.json()[k] for k in ("username", "role", "disabled")} == \
        {"username": "acc-new.one", "role": "viewer", "disabled": False}
    missing = admin.get("/api/users/nobody-here")
    assert missing.status_code == 404 and missing.json()["error"]["field"] == "username"
