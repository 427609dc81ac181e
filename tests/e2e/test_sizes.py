"""The web app tells the truth at every size (issue 24 §2): at 1280 x 720 nothing covers the rover or
the path in the default 3D framing, each angle plot has readable ticks on both axes, the path ribbon
and the hazards are legible in the 3D view, and the Rover preset select shows its whole name; at 1920 x 1080 and
2560 x 1440 the plots keep their ticks and the select its name. What is measured is what is drawn:
canvas pixels of the 3D view and of the plots, boxes of the page's elements."""
import numpy as np
import pytest
from playwright.sync_api import expect

from ui import box_still, make_plan, open_plan, scene_image, scene_still, screenshot, server_with_users

SIZES = [(1280, 720), (1920, 1080), (2560, 1440)]
SAFE = (46, 204, 64)  # the ribbon's colour of a safe sample (ui/colours.ts)


@pytest.fixture(scope="module")
def server(request):
    return server_with_users(request, sizer="planner")


@pytest.fixture(scope="module")
def bounds(server):
    with server.client() as c:
        return c.get(f"/api/terrains/{c.get('/api/plans').json()[0]['terrain_id']}").json()["info"]["bounds"]


def at(bounds, fx, fy):
    """The point at fractions (fx, fy) of the terrain's bounds."""
    x0, y0, x1, y1 = bounds
    return (round(x0 + fx * (x1 - x0), 2), round(y0 + fy * (y1 - y0), 2))


def open_sized(server, browser, name, waypoints, hazards=(), size=(1280, 720)):
    make_plan(server, name, waypoints, hazards)
    page = browser.new_page(viewport={"width": size[0], "height": size[1]})
    open_plan(page, server, "sizer", name)
    expect(page.get_by_test_id("scene-3d")).to_have_attribute("data-ready", "true", timeout=90_000)
    expect(page.get_by_role("region", name="Angle plots")).to_have_attribute("data-ready", "true", timeout=90_000)
    scene_still(page)  # its last frame, not one 500 ms after it was ready
    return page


def seek(page, s):
    before = int(page.get_by_test_id("scene-3d").get_attribute("data-frames"))
    page.get_by_role("slider", name="Playback position").fill(str(s))
    page.wait_for_function(f"() => Number(document.querySelector('[data-testid=scene-3d]').dataset.frames) > {before}")
    scene_still(page)  # the new position drawn, and whatever it brought in (a fixed 200 ms before)


def changed(a, b):
    return np.abs(a[..., :3] - b[..., :3]).sum(axis=2) > 60


def inside(box, x, y, margin=0):
    return box["x"] - margin <= x <= box["x"] + box["width"] + margin and \
        box["y"] - margin <= y <= box["y"] + box["height"] + margin


def test_nothing_covers_the_rover_at_the_start_of_the_path(server, browser, bounds):
    # A route from the terrain's south-west corner: in the default framing its start is at the lower
    # left of the 3D view, where the close-up is.
    page = open_sized(server, browser, "Sizes rover", [at(bounds, 0.12, 0.15), at(bounds, 0.5, 0.45), at(bounds, 0.88, 0.6)])
    length = float(page.get_by_role("slider", name="Playback position").get_attribute("max"))
    seek(page, length / 2)
    middle = scene_image(page)
    seek(page, length)
    end = scene_image(page)
    seek(page, 0)
    start = scene_image(page)
    # The rover at the start: what differs from both other positions.
    rows, cols = np.nonzero(changed(start, middle) & changed(start, end))
    assert len(rows) > 10, "the rover at the start of the path is not in the default framing"
    canvas = page.get_by_role("img", name="3D view of the terrain, path and rover").bounding_box()
    rover = (canvas["x"] + cols.mean(), canvas["y"] + rows.mean())
    # A low 3D view starts with the close-up folded to its button; unfolded, it is clear of the rover too.
    expect(page.get_by_role("button", name="Show close-up")).to_be_visible()
    for name in ("Show close-up", "Follow camera"):
        box = page.get_by_role("button", name=name).bounding_box()
        assert not inside(box, *rover, margin=4), f"{name} {box} covers the rover at {rover}"
    page.get_by_role("button", name="Show close-up").click()
    closeup = page.get_by_role("region", name="Rover close-up")
    expect(closeup).to_contain_text("pitch")
    for box in (box_still(closeup), box_still(page.get_by_role("button", name="Hide close-up"))):  # once placed
        assert not inside(box, *rover, margin=4), f"{box} covers the rover at {rover}"
    screenshot(page, "sizes-rover-1280x720")
    page.close()


def test_the_path_ribbon_and_a_hazard_are_legible_in_3d(server, browser, bounds):
    route = [at(bounds, 0.15, 0.5), at(bounds, 0.85, 0.5)]  # straight east: a column crosses it once
    hazard = (*at(bounds, 0.5, 0.75), 1.5, "rock")
    with_hazard = open_sized(server, browser, "Sizes ribbon", route, [hazard])
    image = scene_image(with_hazard)
    ribbon = (np.abs(image[..., :3] - np.array(SAFE)).sum(axis=2) < 40)
    cols = np.nonzero(ribbon.any(axis=0))[0]
    span = cols.max() - cols.min()
    middle = [c for c in range(cols.min() + span // 3, cols.max() - span // 3) if ribbon[:, c].any()]
    widths = [int(ribbon[:, c].sum()) for c in middle]
    width = float(np.median(widths))
    assert width >= 6, f"the path ribbon is {width} px wide in the default framing"
    # ... and nothing lies over it: the canvas is what is under every point of its middle third.
    canvas = with_hazard.get_by_role("img", name="3D view of the terrain, path and rover").bounding_box()
    points = [(canvas["x"] + c, canvas["y"] + float(np.nonzero(ribbon[:, c])[0].mean())) for c in middle[::5]]
    covered = with_hazard.evaluate("""(points) => points.filter(([x, y]) =>
      document.elementFromPoint(x, y)?.tagName !== 'CANVAS').length""", points)
    assert covered == 0, f"{covered} of {len(points)} points of the ribbon are covered"
    screenshot(with_hazard.get_by_test_id("scene-3d"), "sizes-ribbon-1280x720")

    # The hazard: what differs from the same plan without it, strongly, over most of its disc.
    without = open_sized(server, browser, "Sizes ribbon bare", route)
    bare = scene_image(without)
    strong = int(changed(image, bare).sum())
    per_metre = span / (0.7 * (bounds[2] - bounds[0]))  # the route's 70 % of the terrain, in pixels
    disc = np.pi * (hazard[2] * per_metre) ** 2 * 0.5  # the disc seen from 30 degrees or more above
    assert strong >= 0.6 * disc, f"{strong} pixels show the hazard, of a disc of about {disc:.0f}"
    with_hazard.close()
    without.close()


TICK_LABELS = """(figure) => {
  // Tick labels as drawn: the runs of the axis colour in the strips left of and below the plotting area.
  const canvas = figure.querySelector('canvas'), over = figure.querySelector('.u-over');
  const c = canvas.getBoundingClientRect(), o = over.getBoundingClientRect();
  const px = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
  const text = (x, y) => { const i = 4 * (y * canvas.width + x);
    return Math.abs(px[i] - 200) + Math.abs(px[i + 1] - 184) + Math.abs(px[i + 2] - 172) < 90 && px[i + 3] > 128; };
  const runs = (marks, gap) => { let n = 0, last = -1e9;
    marks.forEach((m, k) => { if (m) { if (k - last > gap) n++; last = k; } }); return n; };
  const left = Math.round(o.left - c.left) - 8, top = Math.round(o.top - c.top), bottom = Math.round(o.bottom - c.top);
  const rows = [];
  for (let y = top - 6; y < bottom + 6; y++) { let m = false; for (let x = 0; x < left; x++) m = m || text(x, y); rows.push(m); }
  const cols = [];
  for (let x = Math.round(o.left - c.left) - 10; x < Math.round(o.right - c.left) + 10; x++) {
    let m = false; for (let y = bottom + 8; y < canvas.height; y++) m = m || text(x, y); cols.push(m); }
  return {y: runs(rows, 3), x: runs(cols, 8), height: o.height};
}"""


@pytest.mark.parametrize("width, height", SIZES, ids=["1280x720", "1920x1080", "2560x1440"])
def test_each_plot_has_readable_ticks_and_the_preset_select_its_name(server, browser, bounds, width, height):
    page = open_sized(server, browser, f"Sizes plots {width}", [at(bounds, 0.2, 0.3), at(bounds, 0.5, 0.6),
                                                                at(bounds, 0.8, 0.4)], size=(width, height))
    figures = page.get_by_role("region", name="Angle plots").locator("figure")
    expect(figures).to_have_count(2)
    for k in range(2):
        figure = figures.nth(k)
        figure.scroll_into_view_if_needed()
        found = figure.evaluate(TICK_LABELS)
        assert found["x"] >= 3 and found["y"] >= 3, f"plot {k} at {width}x{height}: {found}"
        assert found["height"] >= 100, f"plot {k} at {width}x{height}: {found}"
    select = page.get_by_role("combobox", name="Rover preset")
    expect(select).to_contain_text("Perseverance")
    fits = select.evaluate("""(s) => {
      const ctx = document.createElement('canvas').getContext('2d'); const st = getComputedStyle(s);
      ctx.font = st.font;
      const text = ctx.measureText(s.options[s.selectedIndex].text).width;
      return [text + parseFloat(st.paddingLeft) + parseFloat(st.paddingRight) + 20, s.clientWidth]; }""")
    assert fits[0] <= fits[1], f"the select shows {fits[1]} px of a name {fits[0]:.0f} px wide"
    page.evaluate("scrollTo(0, 0)")
    screenshot(page, f"sizes-plan-{width}x{height}")
    page.close()
