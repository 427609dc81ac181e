"""The plan view in a real browser: the hazard window, waypoint clicks, the coloured path."""

import pytest
from playwright.sync_api import expect

from ui import PASSWORD, make_plan, open_plan, server_with_users


@pytest.fixture(scope="module")
def server(request, tmp_path_factory):
    s = server_with_users(request, ana="scientist", pat="planner")
    return s


@pytest.fixture(scope="module")
def drive(server):
    """This module's plan on the default terrain, empty as a fresh server's "First drive" (which a module
    on the shared server never edits)."""
    return make_plan(server, "Plan view drive", [])


@pytest.fixture
def page(server, drive, browser):
    page = browser.new_page(viewport={"width": 1200, "height": 800})
    open_plan(page, server, "ana", drive["name"])
    yield page


def world_to_screen(page, x, y):
    """Where world (x, y) is on screen, from the canvas box and the 100 m terrain fitted into it."""
    box = page.get_by_role("img", name="Overhead view of the terrain").bounding_box()
    scale = min(box["width"] / 100, box["height"] / 100)
    return (box["x"] + box["width"] / 2 + (x - 50) * scale, box["y"] + box["height"] / 2 - (y - 50) * scale)


def pixel(page, x, y):
    box = page.get_by_role("img", name="Overhead view of the terrain").bounding_box()
    sx, sy = world_to_screen(page, x, y)
    return page.evaluate("([x, y]) => Array.from(document.querySelector('canvas').getContext('2d')"
                         ".getImageData(x, y, 1, 1).data)", [sx - box["x"], sy - box["y"]])


def test_cursor_readout_shows_position_and_height(page, server):
    import re

    import wits

    page.mouse.move(*world_to_screen(page, 30, 40))
    readout = page.get_by_test_id("cursor-readout")
    expect(readout).to_contain_text(re.compile(r"z -?\d+\.\d\d m"))  # once the heights have arrived
    x, y, z = map(float, re.findall(r"-?\d+\.\d+", readout.inner_text()))
    assert abs(x - 30) < 0.3 and abs(y - 40) < 0.3  # within a pixel or two of the pointer
    terrain = wits.Terrain.synthetic(seed=1, size_m=100, cell_size=0.1)
    assert abs(z - float(terrain.height(x, y))) < 0.05


def test_hazard_window_then_waypoints_give_a_coloured_path(page):
    import re

    page.get_by_role("button", name="Add hazard").click()
    page.mouse.click(*world_to_screen(page, 50, 50))
    dialog = page.get_by_role("dialog", name="Hazard")
    expect(dialog).to_be_visible()
    assert abs(float(dialog.get_by_label("X (m)").input_value()) - 50) < 0.5
    # Pre-filled from the terrain (as soon as the heights have arrived, if the click came first).
    expect(dialog.get_by_label("Height (m)")).to_have_value(re.compile(r"^-?\d+\.\d\d$"))
    dialog.get_by_label("Radius (m)").fill("-2")
    dialog.get_by_role("button", name="Save").click()
    expect(dialog.get_by_role("alert").filter(has_text="greater than 0")).to_be_visible()
    dialog.get_by_label("Radius (m)").fill("3")
    dialog.get_by_label("Comment").fill("boulder field")
    dialog.get_by_role("button", name="Save").click()
    expect(dialog).to_be_hidden()
    page.get_by_role("button", name="Add waypoints").click()
    page.mouse.click(*world_to_screen(page, 20, 50))
    page.mouse.click(*world_to_screen(page, 80, 50))
    check = page.get_by_role("region", name="Path check")
    # The first simulation of a server process also loads the compiled solver: allow for it.
    # 60 m give or take the pixel each click may land off (about 0.3 m at this zoom).
    expect(check).to_contain_text(re.compile(r"(59\.[5-9]|60\.[0-4]) m: safe \d+\.\d m, risky \d+\.\d m, collision [1-9]"),
                                  timeout=30_000)
    r, g, b, _ = pixel(page, 50, 50)          # on the path, inside the hazard: red
    assert r > 200 and g < 80 and b < 80, (r, g, b)
    r, g, b, _ = pixel(page, 32, 50)          # far from it (and from the rover marker at the start): green
    assert g > 150 and r < 120, (r, g, b)
    r, g, b, _ = pixel(page, 50, 53)          # the hazard's rim is yellow
    assert r > 200 and g > 180 and b < 100, (r, g, b)
    spans = check.get_by_role("list", name="Risky and collision spans")
    collision = spans.get_by_role("button").filter(has_text=re.compile(r"^collision .*boulder field"))
    expect(collision).to_have_count(1)
    collision.click()                          # selects that place: a white ring on the path
    sx, sy = world_to_screen(page, 50, 50)
    box = page.get_by_role("img", name="Overhead view of the terrain").bounding_box()
    ring = page.evaluate("([x, y]) => Array.from(document.querySelector('canvas').getContext('2d')"
                         ".getImageData(x, y, 1, 1).data)", [sx - box["x"] + 9, sy - box["y"]])
    assert min(ring[:3]) > 200, ring
    page.get_by_role("button", name="Undo").click()     # the second waypoint goes
    expect(check).to_contain_text("click at least two waypoints")
    page.get_by_role("button", name="Redo").click()
    expect(check).to_contain_text(re.compile(r"collision [1-9]"))


# Sets window.__answersRead[mark] once the app has read the body of an answer carrying the header
# x-test-mark: <mark> and run what it does with it: the flag is set in a task after the body's promise
# settled, so every continuation the app chained on it (microtasks) has run by then.
MARK_ANSWERS_READ = """
window.__answersRead = {};
for (const method of ["text", "json", "arrayBuffer"]) {
  const read = Response.prototype[method];
  Response.prototype[method] = function () {
    const body = read.call(this);
    const mark = this.headers.get("x-test-mark");
    if (mark) body.finally(() => setTimeout(() => { window.__answersRead[mark] = true; }, 0));
    return body;
  };
}
"""


def test_a_late_answer_about_an_older_revision_does_not_roll_the_plan_back(server, browser):
    """Regression: an answer about an older revision arriving last reset the view's revision, so the
    next edit was refused as stale. A colleague makes two changes; the simulation fetched for the first
    is held back until the second's has been taken in, then the user edits."""
    import re

    with server.client() as admin:  # a plan of its own: no waypoints yet, whatever ran before
        r = admin.post("/api/plans", json={"name": "Late answers", "terrain_id": 1})
        assert r.status_code == 201, r.text
        plan = r.json()
    page = browser.new_page(viewport={"width": 1200, "height": 800})
    held = []

    def hold_first(route):
        if not held:
            held.append((route, route.fetch()))  # the answer about the first change, kept for later
            return
        response = route.fetch()
        route.fulfill(response=response, headers={**response.headers, "x-test-mark": "current"})

    page.route(re.compile(r".*/api/plans/\d+/simulation$"), hold_first)
    page.add_init_script(MARK_ANSWERS_READ)
    open_plan(page, server, "ana", "Late answers")  # one request for the plan's state: no /simulation
    check = page.get_by_role("region", name="Path check")
    expect(check).to_contain_text("click at least two waypoints")
    with server.client() as colleague:
        first = colleague.post(f"/api/plans/{plan['id']}/hazards", json={"x": 40, "y": 70, "radius": 1,
                                                                         "revision": plan["revision"]})
        assert first.status_code == 201, first.text
        for _ in range(600):  # until the app asks what the first change altered (Playwright runs the
            if held:          # route handler while the page waits)
                break
            page.wait_for_timeout(50)
        assert held, "the first change's simulation was never asked for"
        second = colleague.post(f"/api/plans/{plan['id']}/hazards", json={"x": 45, "y": 70, "radius": 1,
                                                                          "revision": first.json()["revision"]})
        assert second.status_code == 201, second.text
    page.wait_for_function("() => window.__answersRead.current === true")  # the second change, taken in
    route, response = held[0]
    route.fulfill(response=response, headers={**response.headers, "x-test-mark": "late"})  # the older answer
    page.wait_for_function("() => window.__answersRead.late === true")  # and the app has taken it in
    page.get_by_role("button", name="Add waypoints").click()
    page.mouse.click(*world_to_screen(page, 30, 80))
    page.mouse.click(*world_to_screen(page, 60, 80))
    expect(check).to_contain_text(re.compile(r"\d+\.\d m: safe"), timeout=30_000)
    expect(check.get_by_role("alert")).to_have_text("")


def test_the_waypoints_panel_edits_and_deletes(server, browser):
    import re

    with server.client() as admin:
        r = admin.post("/api/plans", json={"name": "Panel edits", "terrain_id": 1})
        pid = r.json()["id"]
        admin.put(f"/api/plans/{pid}/waypoints", json={"waypoints": [{"x": 20, "y": 30}, {"x": 60, "y": 30}],
                                                       "revision": r.json()["revision"]})
    page = browser.new_page(viewport={"width": 1200, "height": 800})
    open_plan(page, server, "ana", "Panel edits")
    panel = page.get_by_role("region", name="Waypoints")
    check = page.get_by_role("region", name="Path check")
    expect(check).to_contain_text(re.compile(r"^Path check40\.0 m"), timeout=30_000)
    x2 = panel.get_by_label("Waypoint 2 X (m)")
    expect(x2).to_have_value("60.00")
    x2.fill("80")
    x2.press("Enter")
    expect(check).to_contain_text(re.compile(r"60\.0 m: safe"), timeout=30_000)
    panel.get_by_role("button", name="Delete waypoint 1").click()
    expect(check).to_contain_text("click at least two waypoints")
    expect(panel.get_by_role("listitem")).to_have_count(1)
    page.get_by_role("button", name="Undo").click()
    expect(panel.get_by_role("listitem")).to_have_count(2)
    with server.client() as admin:
        assert admin.get(f"/api/plans/{pid}/waypoints").json()["waypoints"] == [{"x": 20, "y": 30},
                                                                                {"x": 80, "y": 30}]


def test_a_colleagues_edits_appear_live(server, browser):
    import re

    with server.client() as admin:
        admin.post("/api/users", json={"username": "ben", "password": PASSWORD, "role": "scientist"})
        r = admin.post("/api/plans", json={"name": "Shared drive", "terrain_id": 1})
        pid = r.json()["id"]
    ana = browser.new_context(viewport={"width": 1200, "height": 800}).new_page()
    ben = browser.new_context(viewport={"width": 1200, "height": 800}).new_page()
    open_plan(ana, server, "ana", "Shared drive")
    open_plan(ben, server, "ben", "Shared drive")
    ben_check = ben.get_by_role("region", name="Path check")
    expect(ben_check).to_contain_text("click at least two waypoints", timeout=30_000)
    ana.get_by_role("button", name="Add waypoints").click()
    ana.mouse.click(*world_to_screen(ana, 20, 60))
    ana.mouse.click(*world_to_screen(ana, 70, 60))
    expect(ben_check).to_contain_text(re.compile(r"(49|50)\.\d m: safe"), timeout=5_000)
    expect(ben.get_by_role("region", name="Waypoints").get_by_role("listitem")).to_have_count(2)
    with server.client() as admin:
        revision = admin.get(f"/api/plans/{pid}").json()["revision"]
        admin.post(f"/api/plans/{pid}/hazards", json={"x": 45, "y": 60, "radius": 2, "comment": "new scarp",
                                                      "revision": revision})
    expect(ana.get_by_role("region", name="Path check")).to_contain_text("new scarp", timeout=5_000)
    expect(ben_check).to_contain_text("new scarp", timeout=5_000)


def test_settings_change_the_classes_and_bad_ones_are_explained(server, browser):
    import re

    with server.client() as admin:
        r = admin.post("/api/plans", json={"name": "Settings drive", "terrain_id": 1})
        pid, rev = r.json()["id"], r.json()["revision"]
        rev = admin.post(f"/api/plans/{pid}/hazards", json={"x": 50, "y": 25, "radius": 1, "revision": rev}).json()["revision"]
        admin.put(f"/api/plans/{pid}/waypoints", json={"waypoints": [{"x": 20, "y": 20}, {"x": 80, "y": 20}],
                                                       "revision": rev})
    page = browser.new_page(viewport={"width": 1200, "height": 900})
    open_plan(page, server, "pat", "Settings drive")
    check = page.get_by_role("region", name="Path check")
    expect(check).to_contain_text(re.compile(r"risky 0\.0 m, collision 0\.0 m"), timeout=30_000)
    settings = page.get_by_role("form", name="Settings")
    settings.get_by_label("Safe distance (m)").fill("0.1")
    settings.get_by_role("button", name="Apply settings").click()
    expect(settings.get_by_role("alert").filter(has_text="greater than the collision distance")).to_be_visible()
    settings.get_by_label("Safe distance (m)").fill("5")
    settings.get_by_label("Rover preset").select_option("osr")
    settings.get_by_role("button", name="Apply settings").click()
    expect(check).to_contain_text(re.compile(r"risky [1-9]"), timeout=30_000)
    with server.client() as admin:
        plan = admin.get(f"/api/plans/{pid}").json()
        assert plan["settings"]["safe_distance"] == 5 and plan["rover"] == "osr"
    page.get_by_role("button", name="Undo").click()
    expect(check).to_contain_text(re.compile(r"risky 0\.0 m"), timeout=30_000)
