"""Keyboard only (issue 15, WCAG 2.1.1): a hazard placed at the map's centre and moved to typed
coordinates, waypoints added at the centre as the arrow keys pan, and the playback position moved:
every step by Tab, Enter, arrows and typing; and the focus is visible where it is."""
import re

import pytest
from playwright.sync_api import expect

from ui import make_plan, open_plan, server_with_users


@pytest.fixture(scope="module")
def server(request):
    return server_with_users(request, kay="scientist")


def tab_to(page, locator, limit=80):
    """Press Tab until ``locator`` has the focus (as a keyboard user gets there), failing after ``limit``."""
    for _ in range(limit):
        page.keyboard.press("Tab")
        if locator.evaluate("e => e === document.activeElement"):
            return
    pytest.fail(f"{locator} is not reachable with Tab")


def test_hazards_waypoints_and_playback_by_keyboard_alone(server, browser):
    plan = make_plan(server, "Keyboard plan", [])
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    open_plan(page, server, "kay", plan["name"])
    the_map = page.get_by_role("img", name="Overhead view of the terrain")
    expect(page.get_by_test_id("overhead-view")).to_have_attribute("data-ready", "true", timeout=30_000)

    add_hazard = page.get_by_role("button", name="Add hazard")
    tab_to(page, add_hazard)
    outline = add_hazard.evaluate("e => getComputedStyle(e).outlineStyle + ' ' + getComputedStyle(e).outlineWidth")
    assert outline.startswith("solid") and not outline.endswith(" 0px"), outline  # the focus is visible
    page.keyboard.press("Enter")
    expect(add_hazard).to_have_attribute("aria-pressed", "true")
    tab_to(page, the_map)
    page.keyboard.press("Enter")  # a hazard at the map's centre: the window opens there
    dialog = page.get_by_role("dialog", name="Hazard")
    expect(dialog).to_be_visible()
    centre = (float(dialog.get_by_label("X (m)").input_value()), float(dialog.get_by_label("Y (m)").input_value()))
    assert all(abs(c - 50) < 1 for c in centre), centre  # the 100 m terrain, fitted: its centre
    dialog.get_by_label("X (m)").fill("62.5")  # typed coordinates
    dialog.get_by_label("Y (m)").fill("40")
    dialog.get_by_label("Radius (m)").fill("2")
    dialog.get_by_label("Comment").fill("typed by keyboard")
    tab_to(page, dialog.get_by_role("button", name="Save"))
    page.keyboard.press("Enter")
    expect(dialog).to_be_hidden()
    with server.client() as c:
        hazards = c.get(f"/api/plans/{plan['id']}/hazards").json()
    assert [(h["x"], h["y"], h["radius"], h["comment"]) for h in hazards] == [(62.5, 40.0, 2.0, "typed by keyboard")]

    add_waypoints = page.get_by_role("button", name="Add waypoints")
    tab_to(page, add_waypoints)
    page.keyboard.press("Enter")
    tab_to(page, the_map)
    page.keyboard.press("Enter")
    view = page.get_by_test_id("overhead-view")
    completes = int(view.get_attribute("data-render-complete"))
    for _ in range(6):
        page.keyboard.press("ArrowLeft")  # pans: the centre moves
    # The pan animates: OpenLayers completes a render (every tile drawn) only once the view is still.
    page.wait_for_function("(n) => Number(document.querySelector('[data-testid=overhead-view]')"
                           ".dataset.renderComplete) > n", arg=completes)
    page.keyboard.press("Enter")
    expect(page.get_by_role("region", name="Path check")).to_contain_text(re.compile(r"\d+\.\d m: "), timeout=60_000)
    with server.client() as c:
        waypoints = c.get(f"/api/plans/{plan['id']}/waypoints").json()["waypoints"]
    assert len(waypoints) == 2 and waypoints[0]["x"] != waypoints[1]["x"], waypoints

    slider = page.get_by_role("slider", name="Playback position")
    tab_to(page, slider)
    page.keyboard.press("End")
    distance = page.get_by_role("status", name="Distance along the path").or_(page.get_by_label("Distance along the path"))
    expect(distance.first).not_to_have_text("0.0 m")
    end = distance.first.inner_text()
    page.keyboard.press("Home")
    expect(distance.first).to_have_text(re.compile(r"^0\.0"))
    assert end != distance.first.inner_text()
    page.close()
