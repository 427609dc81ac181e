"""The web app in a real browser: log in, see the plans, create one, log out."""
import re
from pathlib import Path

import pytest
from playwright.sync_api import expect

from ui import log_in, server_with_users


@pytest.fixture(scope="module")
def server(request, tmp_path_factory):
    if not (Path(__file__).resolve().parents[2] / "frontend" / "dist" / "index.html").exists():
        pytest.fail("the frontend is not built: `make test` builds it first")
    s = server_with_users(request, pat="planner", ana="scientist")
    return s


@pytest.fixture
def page(server, browser):
    page = browser.new_page()
    page.goto(server.url)
    yield page


def test_a_wrong_password_is_explained_next_to_the_field(page):
    log_in(page, "pat", "not it")
    expect(page.get_by_role("alert").filter(has_text="wrong user name or password")).to_be_visible()
    expect(page.get_by_role("region", name="Plan list")).to_have_count(0)


def test_a_planner_logs_in_sees_the_plans_and_creates_one(page):
    log_in(page, "pat")
    plans = page.get_by_role("list", name="Plans")
    expect(plans).to_contain_text("First drive")
    page.get_by_label("Plan name").fill("Rim traverse")
    page.get_by_label("Terrain seed").fill("7")
    page.get_by_label("Rover").select_option("msl")
    page.get_by_role("button", name="Create plan").click()
    expect(plans.get_by_role("listitem").filter(has_text="Rim traverse")).to_contain_text(re.compile(r"msl on Synthetic \(seed 7\)"))
    page.reload()  # the session survives a reload
    expect(page.get_by_role("list", name="Plans")).to_contain_text("Rim traverse")
    page.get_by_role("button", name="Log out").click()
    expect(page.get_by_role("button", name="Log in")).to_be_visible()


def test_a_scientist_cannot_create_plans_and_is_told_why(page):
    log_in(page, "ana")
    expect(page.get_by_role("list", name="Plans")).to_contain_text("First drive")
    page.get_by_label("Plan name").fill("Not mine to make")
    page.get_by_role("button", name="Create plan").click()
    expect(page.get_by_role("alert").filter(has_text="planner")).to_be_visible()
