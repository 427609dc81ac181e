"""Accounts in the app (issue 15): one's own password and API tokens on the Account page, and an admin's
users and plan members on the Admin page, as a team uses them (roles and labels, no curl)."""
import re

import httpx
import pytest
from playwright.sync_api import expect

from ui import PASSWORD, log_in, make_plan, server_with_users

ADMIN_PASSWORD = "the admin's browser password"


@pytest.fixture(scope="module")
def server(request):
    s = server_with_users(request, uma="scientist", ugo="viewer")
    with s.client() as admin:  # the bootstrap admin logs in with a password of its own
        admin.patch("/api/users/admin", json={"password": ADMIN_PASSWORD}).raise_for_status()
    return s


def logged_in(browser, server, user, password=PASSWORD):
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    page.goto(server.url)
    log_in(page, user, password)
    expect(page.get_by_role("list", name="Plans")).to_be_visible()
    return page


def test_a_user_changes_their_password_and_manages_their_tokens(server, browser):
    page = logged_in(browser, server, "uma")
    page.get_by_role("navigation", name="Pages").get_by_role("link", name="Account").click()
    form = page.get_by_role("form", name="Change password")
    form.get_by_label("Current password").fill("not my password")
    form.get_by_label("New password", exact=True).fill("uma's new password")
    form.get_by_label("New password again").fill("uma's new password")
    form.get_by_role("button", name="Change password").click()
    expect(form.get_by_label("Current password")).to_have_accessible_description("that is not your current password")
    form.get_by_label("Current password").fill(PASSWORD)
    form.get_by_role("button", name="Change password").click()
    expect(form.get_by_role("status")).to_contain_text("Password changed")

    tokens = page.get_by_role("region", name="API tokens")
    tokens.get_by_label("Token name").fill("laptop script")
    tokens.get_by_label("Expires in (days)").fill("30")
    tokens.get_by_role("button", name="Create token").click()
    secret = tokens.get_by_role("textbox", name="New token")
    expect(secret).to_have_value(re.compile(r"^wits_[0-9A-Za-z]{40}$"))
    token = secret.input_value()
    mine = tokens.get_by_role("list", name="Your tokens")
    expect(mine).to_contain_text(f"laptop script {token[:9]}…")
    expect(mine).to_contain_text("expires ")
    with httpx.Client(base_url=server.url, headers={"Authorization": f"Bearer {token}"}) as script:
        assert script.get("/api/me").json()["username"] == "uma"
        mine.get_by_role("button", name="Revoke laptop script").click()
        expect(mine).not_to_contain_text("laptop script")
        assert script.get("/api/me").status_code == 401

    page.get_by_role("button", name="Log out").click()
    log_in(page, "uma", "uma's new password")
    expect(page.get_by_role("heading", name="Account")).to_be_visible()  # back where they were
    page.close()


def test_an_admin_manages_users_and_plan_members(server, browser):
    plan = make_plan(server, "Members plan", [])
    page = logged_in(browser, server, "admin", ADMIN_PASSWORD)
    page.get_by_role("navigation", name="Pages").get_by_role("link", name="Admin").click()
    users = page.get_by_role("region", name="Users")
    new = users.get_by_role("form", name="New user")
    new.get_by_label("User name").fill("uli")
    new.get_by_label("Password").fill("uli's first password")
    new.get_by_label("Role of the new user").select_option("scientist")
    new.get_by_role("button", name="Create user").click()
    expect(users.get_by_role("status")).to_contain_text("uli can log in now")
    users.get_by_label("Role of uli").select_option("planner")
    expect(users.get_by_role("status")).to_contain_text("uli is now a planner")
    users.get_by_label("Disable uli").check()
    expect(users.get_by_role("status")).to_contain_text("uli is disabled")
    with httpx.Client(base_url=server.url) as c:
        assert c.post("/api/auth/login", json={"username": "uli", "password": "uli's first password"}).status_code == 401
        fresh = users.get_by_label("New password for uli")
        fresh.fill("set by the admin")
        # The list refreshes after each change: what is being typed in a row survives it.
        with page.expect_response(lambda r: r.url.endswith("/api/users") and r.request.method == "GET"):
            users.get_by_label("Disable uli").uncheck()
        expect(users.get_by_role("status")).to_contain_text("uli is enabled again")
        expect(fresh).to_have_value("set by the admin")
        users.get_by_role("row", name=re.compile("^uli")).get_by_role("button", name="Set").click()
        expect(users.get_by_role("status")).to_contain_text("uli's password is set")
        expect(fresh).to_have_value("")  # set: not left in the field
        r = c.post("/api/auth/login", json={"username": "uli", "password": "set by the admin"})
        assert r.status_code == 200 and r.json()["role"] == "planner"

    members = page.get_by_role("region", name="Plan members")
    members.get_by_label("Plan", exact=True).select_option(label="Members plan")
    members.get_by_label("Member", exact=True).fill("ugo")
    members.get_by_label("Role on the plan").select_option("scientist")
    members.get_by_role("button", name="Add member").click()
    expect(members.get_by_role("list", name="Members")).to_contain_text("ugo")
    with server.client() as admin:
        assert {"username": "ugo", "role": "scientist"} in admin.get(f"/api/plans/{plan['id']}/members").json()
    members.get_by_role("button", name="Remove ugo").click()
    expect(members.get_by_role("list", name="Members")).not_to_contain_text("ugo")
    page.close()


def test_only_admins_see_the_admin_page(server, browser):
    page = logged_in(browser, server, "ugo")
    expect(page.get_by_role("navigation", name="Pages").get_by_role("link", name="Admin")).to_have_count(0)
    page.goto(server.url + "/#/admin")
    expect(page.get_by_role("list", name="Plans")).to_be_visible()  # the plan list instead
    expect(page.get_by_role("region", name="Users")).to_have_count(0)
    page.close()


def test_a_plan_page_whose_account_is_disabled_meanwhile_returns_to_the_login(server, browser):
    """The plan's socket is closed with 4401 when the account is disabled (issue 23): the page shows the
    login form instead of asking again every second."""
    with server.client() as admin:
        r = admin.post("/api/users", json={"username": "ulf", "password": PASSWORD, "role": "scientist"})
        assert r.status_code in (201, 409), r.text
        admin.patch("/api/users/ulf", json={"disabled": False}).raise_for_status()
    make_plan(server, "Ulf's drive", [(10, 10), (30, 20)])
    page = logged_in(browser, server, "ulf")
    sockets = []
    page.on("websocket", sockets.append)
    with page.expect_websocket(lambda ws: "/events" in ws.url) as first:
        page.get_by_role("link", name="Ulf's drive").click()
    first.value.wait_for_event("framereceived")  # open, and the plan's presence came
    assert len(sockets) == 1
    with server.client() as admin:
        admin.patch("/api/users/ulf", json={"disabled": True}).raise_for_status()
    try:
        expect(page.get_by_role("form", name="Log in")).to_be_visible(timeout=10_000)
        page.wait_for_timeout(2500)  # longer than the 1 s after which a dropped socket is opened again
        assert len(sockets) == 1, [s.url for s in sockets]
    finally:
        with server.client() as admin:
            admin.patch("/api/users/ulf", json={"disabled": False}).raise_for_status()
    page.close()
