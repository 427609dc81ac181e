"""Accessibility (issue 15; WCAG 2.1 AA, Section 508): axe-core (the npm package the frontend pins) finds
no serious or critical violation on the login page, the plan list, the plan view, the Hazard dialog,
the Account and the Admin page."""
import json
from pathlib import Path

import pytest
from playwright.sync_api import expect

from ui import PASSWORD, log_in, make_plan, server_with_users

AXE = Path(__file__).resolve().parents[2] / "frontend" / "node_modules" / "axe-core" / "axe.min.js"
TAGS = ["wcag2a", "wcag2aa", "wcag21a", "wcag21aa", "section508"]


@pytest.fixture(scope="module")
def server(request):
    return server_with_users(request, ada="planner", ada_admin="admin")


def serious(page, where):
    """axe's serious and critical violations on the page as it is now (the script injected past the
    app's CSP, which would refuse an inline script, rightly)."""
    page.add_script_tag(path=str(AXE))
    result = page.evaluate("tags => axe.run(document, {runOnly: {type: 'tag', values: tags}})", TAGS)
    found = [v for v in result["violations"] if v["impact"] in ("serious", "critical")]
    return [f"{where}: {v['id']} ({v['impact']}): {v['help']} — " +
            "; ".join(n["target"][0] if isinstance(n["target"][0], str) else json.dumps(n["target"])
                      for n in v["nodes"][:4]) for v in found]


@pytest.fixture
def page(browser):
    context = browser.new_context(bypass_csp=True, viewport={"width": 1400, "height": 900})
    return context.new_page()


def test_no_serious_violations_from_login_to_the_plan_and_the_hazard_dialog(server, page):
    if not AXE.exists():
        pytest.fail("axe-core is not installed: `make setup` installs the frontend's packages")
    plan = make_plan(server, "Accessible plan", [(10, 10), (60, 50)], [(30, 25, 2, "rock")])
    page.goto(server.url)
    expect(page.get_by_role("button", name="Log in")).to_be_visible()
    found = serious(page, "login")
    log_in(page, "ada")
    expect(page.get_by_role("list", name="Plans")).to_contain_text("Accessible plan")
    found += serious(page, "plan list")
    page.get_by_role("link", name=plan["name"]).click()
    expect(page.get_by_role("region", name="Angle plots")).to_have_attribute("data-ready", "true", timeout=60_000)
    found += serious(page, "plan view")
    page.get_by_role("button", name="Add hazard").click()
    page.get_by_role("img", name="Overhead view of the terrain").click()
    expect(page.get_by_role("dialog")).to_be_visible()
    found += serious(page, "hazard dialog")
    assert found == [], "\n".join(found)


def test_no_serious_violations_on_the_account_and_admin_pages(server, page):
    page.goto(server.url)
    log_in(page, "ada_admin")
    expect(page.get_by_role("list", name="Plans")).to_be_visible()
    page.get_by_role("navigation", name="Pages").get_by_role("link", name="Account").click()  # not a plan named "…accounts"
    expect(page.get_by_role("button", name="Create token")).to_be_visible()
    found = serious(page, "account")
    page.get_by_role("navigation", name="Pages").get_by_role("link", name="Admin").click()
    expect(page.get_by_role("table", name="Users")).to_contain_text("ada_admin")
    found += serious(page, "admin")
    assert found == [], "\n".join(found)
