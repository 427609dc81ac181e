"""Playback in a real browser: one clock moves the slider, the Pose readout, the plots' cursor, the
overhead marker and the rover in the 3D view; the path check and the plots seek it."""
import re

import pytest
from playwright.sync_api import expect

from ui import make_plan, open_plan, scene_image, screenshot, server_with_users

# A drive across the default synthetic terrain whose first leg crosses a hazard.
WAYPOINTS = [(20, 30), (60, 30), (80, 60)]
HAZARDS = [(40, 30, 2.0, "boulder"), (70, 85, 6.0, "dune field")]


@pytest.fixture(scope="module")
def server(request, tmp_path_factory):
    s = server_with_users(request, ana="scientist")
    make_plan(s, "Playback drive", WAYPOINTS, HAZARDS)
    return s


@pytest.fixture
def page(server, browser):
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    open_plan(page, server, "ana", "Playback drive")
    expect(page.get_by_test_id("scene-3d")).to_have_attribute("data-ready", "true", timeout=30_000)
    yield page
    assert not errors, errors


def position(page) -> float:
    return float(page.get_by_role("slider", name="Playback position").input_value())


def pose(page) -> dict[str, str]:
    region = page.get_by_role("region", name="Pose")
    names = region.locator("dt").all_inner_texts()
    return dict(zip(names, region.locator("dd").all_inner_texts()))


def scene_pixels(page):
    """The 3D canvas as an (rows, cols, 4) array of RGBA values."""
    return scene_image(page)


def pixels_changed(a, b, channels: int = 1) -> int:
    """How many pixels of two renders differ by more than 30 in their first ``channels`` channels summed
    (red; or red and green)."""
    return int((abs(a[..., :channels] - b[..., :channels]).sum(axis=-1) > 30).sum())


def seek_and_render(page, s: float):
    """Move the slider to ``s`` and wait until the 3D view has rendered the new position."""
    before = int(page.get_by_test_id("scene-3d").get_attribute("data-frames"))
    page.get_by_role("slider", name="Playback position").fill(str(s))
    page.wait_for_function(f"() => Number(document.querySelector('[data-testid=scene-3d]').dataset.frames) > {before}")


def test_play_moves_every_view_and_pause_stops(page):
    length = 40 + (20 ** 2 + 30 ** 2) ** 0.5
    slider = page.get_by_role("slider", name="Playback position")
    expect(slider).not_to_have_attribute("max", "0")  # until the simulation has arrived
    assert abs(float(slider.get_attribute("max")) - length) < 0.1
    before = pose(page)
    page.get_by_role("combobox", name="Playback speed").select_option("20")
    page.get_by_role("button", name="Play").click()
    page.wait_for_function("() => Number(document.querySelector('input[aria-label=\"Playback position\"]').value) > 10")
    page.get_by_role("button", name="Pause").click()
    paused = position(page)
    # The clock advances on animation frames: after 15 more frames (~250 ms at 60 Hz, 5 m at 20×) a
    # running clock would have moved the slider.
    page.evaluate("() => new Promise(done => { let n = 0; const f = () => ++n >= 15 ? done() : requestAnimationFrame(f); "
                  "requestAnimationFrame(f); })")
    assert position(page) == paused  # the clock stopped
    now = pose(page)
    assert now["Distance"] == f"{paused:.2f} m"
    assert now["Pitch"] != before["Pitch"] or now["Roll"] != before["Roll"]
    expect(page.get_by_role("button", name="Play")).to_be_enabled()
    expect(page.get_by_role("button", name="Pause")).to_be_disabled()


def test_seeking_moves_the_rover_in_3d_but_not_the_camera(page):
    seek_and_render(page, 5)
    a = scene_pixels(page)
    seek_and_render(page, 55)
    b = scene_pixels(page)
    changed = pixels_changed(a, b, channels=2)
    total = a.shape[0] * a.shape[1]
    # The rover left one place and appeared at another; the terrain and path stayed put.
    assert 20 < changed < total * 0.05, (changed, total)
    screenshot(page.get_by_test_id("scene-3d"), "scene-3d")
    screenshot(page.get_by_test_id("overhead-view"), "overhead-view")


def test_follow_camera_keeps_the_rover_in_view(page):
    follow = page.get_by_role("button", name="Follow camera")
    expect(follow).to_have_attribute("aria-pressed", "true")  # on by default: it joins the rover on Play
    page.get_by_role("combobox", name="Playback speed").select_option("20")
    page.get_by_role("button", name="Play").click()
    page.wait_for_function("() => Number(document.querySelector('input[aria-label=\"Playback position\"]').value) > 5")
    page.get_by_role("button", name="Pause").click()
    seek_and_render(page, 30)
    a = scene_pixels(page)
    seek_and_render(page, 50)
    b = scene_pixels(page)
    changed = pixels_changed(a, b)
    assert changed > a.shape[0] * a.shape[1] * 0.05  # the whole view moved along with the rover
    screenshot(page.get_by_test_id("scene-3d"), "scene-3d-follow")
    follow.click()  # off: the camera stays where it is while the rover moves on
    expect(follow).to_have_attribute("aria-pressed", "false")
    seek_and_render(page, 40)
    c = scene_pixels(page)
    seek_and_render(page, 45)
    d = scene_pixels(page)
    moved = pixels_changed(c, d)
    assert moved < c.shape[0] * c.shape[1] * 0.05, moved


def test_a_path_check_row_and_a_plot_click_seek_playback(page):
    check = page.get_by_role("region", name="Path check")
    row = check.get_by_role("button", name=re.compile(r"^collision"))
    text = row.inner_text()
    start, end = map(float, re.search(r"(\d+\.\d)–(\d+\.\d) m", text).groups())
    row.click()
    assert start <= position(page) <= end
    assert pose(page)["Distance"] == f"{position(page):.2f} m"
    plots = page.get_by_role("region", name="Angle plots")
    expect(plots).to_have_attribute("data-ready", "true")
    over = plots.locator(".u-over").first
    box = over.bounding_box()
    over.click(position={"x": box["width"] * 0.25, "y": box["height"] / 2})
    length = float(page.get_by_role("slider", name="Playback position").get_attribute("max"))
    assert abs(position(page) - 0.25 * length) < 0.03 * length


def test_a_hazard_in_3d_shows_its_comment_on_hover_and_opens_its_window_on_click(page):
    canvas = page.get_by_role("img", name="3D view of the terrain, path and rover")
    box = canvas.bounding_box()
    found = None
    for j in range(1, 40):  # scan the view: where the camera puts the hazard is the renderer's business
        for i in range(1, 30):
            x, y = box["x"] + box["width"] * i / 30, box["y"] + box["height"] * j / 40
            page.mouse.move(x, y)
            if canvas.get_attribute("title") == "dune field":
                found = (x, y)
                break
        if found:
            break
    assert found, "no point of the 3D view shows the hazard's comment"
    page.mouse.click(*found)
    dialog = page.get_by_role("dialog", name="Hazard")
    expect(dialog).to_be_visible()
    expect(dialog.get_by_label("Comment")).to_have_value("dune field")
    dialog.get_by_role("button", name="Cancel").click()
