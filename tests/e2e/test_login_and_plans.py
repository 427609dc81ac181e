"""The web app in a real browser: log in, see the plans, create one, log out."""
import re
from pathlib import Path

import pytest
from playwright.sync_api import expect

from ui import log_in, scene_still, server_with_users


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


def test_a_new_plan_reuses_an_identical_synthetic_terrain_or_takes_an_existing_one(page, server):
    log_in(page, "pat")
    plans = page.get_by_role("list", name="Plans")
    expect(plans).to_contain_text("First drive")
    for name in ("Reuse one", "Reuse two"):  # seed 4321: made by the first, reused by the second
        page.get_by_label("Plan name").fill(name)
        page.get_by_label("Terrain seed").fill("4321")
        page.get_by_role("button", name="Create plan").click()
        expect(plans.get_by_role("listitem").filter(has_text=name)).to_contain_text("on Synthetic (seed 4321)")
    page.get_by_role("group", name="Terrain").get_by_label("Existing").check()
    expect(page.get_by_label("Terrain seed")).to_be_hidden()
    page.get_by_label("Existing terrain").select_option(label="Synthetic (seed 4321) (synthetic)")
    page.get_by_label("Plan name").fill("Reuse three")
    page.get_by_role("button", name="Create plan").click()
    expect(plans.get_by_role("listitem").filter(has_text="Reuse three")).to_contain_text("on Synthetic (seed 4321)")
    with server.client() as admin:
        made = [p for p in admin.get("/api/plans").json() if p["name"].startswith("Reuse ")]
        same_seed = [t for t in admin.get("/api/terrains").json() if t["params"].get("seed") == 4321]
    assert len(made) == 3 and len({p["terrain_id"] for p in made}) == 1 and len(same_seed) == 1


def test_opening_a_plan_asks_for_each_image_and_grid_once(page, server):
    from ui import make_plan

    make_plan(server, "Requests once", [(10, 10), (60, 50)], [(30, 25, 2, "rock")])
    log_in(page, "pat")
    asked = []
    page.on("request", lambda r: asked.append(r.url))
    page.get_by_role("link", name="Requests once").click()
    expect(page.get_by_role("region", name="Path check")).to_contain_text(re.compile(r"\d+\.\d m: "), timeout=60_000)
    # The first views have asked for what they show: the overhead map has completed a render with every
    # tile loaded, and the 3D view is drawn and still (it was a fixed 1.5 s).
    page.wait_for_function("() => Number(document.querySelector('[data-testid=overhead-view]')"
                           ".dataset.renderComplete) > 0", timeout=60_000)
    expect(page.get_by_test_id("scene-3d")).to_have_attribute("data-ready", "true", timeout=60_000)
    scene_still(page)
    pictures = [u for u in asked if re.search(r"/image|/hillshade/|/ortho/|/heights", u)]
    import collections

    twice = [u for u, n in collections.Counter(pictures).items() if n > 1]
    assert pictures and twice == [], twice
