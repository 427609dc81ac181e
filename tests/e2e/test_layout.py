"""A steady layout (issue 15): the overhead and 3D views keep their size and scale when the path, the
plots and the lists fill in, and the plan page and the plan list fit 1280 x 720 and 2560 x 1440 with no
element wider than its container and no horizontal scrollbar."""
import re

import pytest
from playwright.sync_api import expect

from ui import assert_fits, make_plan, open_plan, scene_still, server_with_users

SIZES = [(1280, 720), (2560, 1440)]

@pytest.fixture(scope="module")
def server(request):
    return server_with_users(request, lia="planner", lay_admin="admin")


def boxes(page):
    return {name: page.get_by_test_id(test_id).bounding_box() for name, test_id in
            (("overhead", "overhead-view"), ("scene", "scene-3d"))}


def readout_at(page, sx, sy):
    page.mouse.move(sx, sy)
    readout = page.get_by_test_id("cursor-readout")
    expect(readout).to_contain_text(re.compile(r"-?\d+\.\d+"))
    return [float(v) for v in re.findall(r"-?\d+\.\d+", readout.inner_text())[:2]]


@pytest.mark.parametrize("width, height", SIZES, ids=["1280x720", "2560x1440"])
def test_the_views_keep_their_size_and_scale_as_the_plan_fills_in(server, browser, width, height):
    plan = make_plan(server, f"Layout fill {width}", [])
    page = browser.new_page(viewport={"width": width, "height": height})
    open_plan(page, server, "lia", plan["name"])
    expect(page.get_by_role("region", name="Angle plots")).to_contain_text("appear once the path")
    before = boxes(page)
    canvas = page.get_by_role("img", name="Overhead view of the terrain").bounding_box()
    probe = (canvas["x"] + canvas["width"] * 0.3, canvas["y"] + canvas["height"] * 0.6)
    seen = readout_at(page, *probe)
    assert_fits(page, f"{width}x{height}, empty plan")

    # A colleague adds hazards and a route: the path, the path check, the plots and the lists fill in.
    with server.client() as c:
        revision = c.get(f"/api/plans/{plan['id']}").json()["revision"]
        for k in range(8):
            revision = c.post(f"/api/plans/{plan['id']}/hazards", json={
                "x": 15 + 9 * k, "y": 20 + 6 * k, "radius": 1.5, "comment": f"a rock with a long comment, number {k}",
                "revision": revision}).json()["revision"]
        c.put(f"/api/plans/{plan['id']}/waypoints", json={"revision": revision, "waypoints": [
            {"x": 8 + 10 * k, "y": 10 + 8 * k} for k in range(9)]}).raise_for_status()
    expect(page.get_by_role("region", name="Angle plots")).to_have_attribute("data-ready", "true", timeout=60_000)
    expect(page.get_by_role("region", name="Path check")).to_contain_text(re.compile(r"\d+\.\d m: "))
    page.wait_for_timeout(500)  # any layout change would have happened
    assert boxes(page) == before
    assert readout_at(page, *probe) == seen  # the same pixel is the same place: the scale did not move
    assert_fits(page, f"{width}x{height}, full plan")
    page.close()


@pytest.mark.parametrize("width, height", SIZES, ids=["1280x720", "2560x1440"])
def test_the_plan_list_the_account_and_the_admin_page_fit(server, browser, width, height):
    from ui import log_in

    page = browser.new_page(viewport={"width": width, "height": height})
    page.goto(server.url)
    log_in(page, "lay_admin")
    expect(page.get_by_role("list", name="Plans")).to_contain_text("First drive")
    assert_fits(page, f"{width}x{height}, plan list")
    page.get_by_role("navigation", name="Pages").get_by_role("link", name="Account").click()  # not a plan named "…accounts"
    expect(page.get_by_role("button", name="Create token")).to_be_visible()
    assert_fits(page, f"{width}x{height}, account")
    page.get_by_role("navigation", name="Pages").get_by_role("link", name="Admin").click()
    expect(page.get_by_role("table", name="Users")).to_contain_text("lay_admin")
    assert_fits(page, f"{width}x{height}, admin")
    page.close()


SKY_ROWS = """() => {
  const c = document.querySelector('[data-testid=scene-3d] canvas');
  const gl = c.getContext('webgl2');
  const px = new Uint8Array(c.width * c.height * 4);
  gl.readPixels(0, 0, c.width, c.height, gl.RGBA, gl.UNSIGNED_BYTE, px);
  let empty = 0;
  for (let y = 0; y < c.height; y++) {
    let all = true;
    for (let x = 0; x < c.width && all; x++) {
      const i = 4 * (y * c.width + x);
      all = Math.abs(px[i] - 26) < 3 && Math.abs(px[i + 1] - 19) < 3 && Math.abs(px[i + 2] - 16) < 3;
    }
    if (all) empty++;
  }
  return [empty, c.height];
}"""


@pytest.mark.parametrize("width, height", SIZES, ids=["1280x720", "2560x1440"])
def test_the_3d_view_frames_the_terrain_not_the_sky(server, browser, width, height):
    plan = make_plan(server, f"Layout sky {width}", [(10, 10), (60, 50)])
    page = browser.new_page(viewport={"width": width, "height": height})
    open_plan(page, server, "lia", plan["name"])
    expect(page.get_by_test_id("scene-3d")).to_have_attribute("data-ready", "true", timeout=60_000)
    scene_still(page)  # its last frame (it was read 500 ms after the first)
    empty, rows = page.evaluate(SKY_ROWS)
    assert empty / rows < 0.05, f"{empty} of {rows} pixel rows are background"
    page.close()
