"""The overhead view at the ortho's own resolution (issue 11): a terrain uploaded with an ortho 4× finer
than its DEM, with a bright square of 4 × 4 ortho pixels painted on a small rock, zoomed in with the
wheel from the whole terrain down to the deepest zoom (4× beyond one screen pixel per ortho pixel).
The square must be there, sharp and 16 screen pixels wide, which only the image tiles at full
resolution can show: the single overhead image of the seed had 2048 pixels for 4096 ortho pixels.
A hazard placed on it gets the rock's height from the full-resolution point query."""
import re
import time

import numpy as np
import pytest
from playwright.sync_api import expect

from ui import open_plan, screenshot, server_with_users, upload_utm_terrain

CELL = 0.4             # DEM cell size (m)
CELLS = 1024           # DEM cells a side: 409.6 m
K = 4                  # ortho pixels per DEM cell a side: 0.1 m, 4096 pixels a side
X0, Y1 = 500000.0, 4000409.6  # the DEM's north-west corner (UTM 11N)
BASE, ROCK = 10.0, 10.75      # the plain and the top of the rock
ROW, COL = 300, 700           # the DEM cell the bright square covers, at the rock's centre
DARK, BRIGHT = 60, 250


def rock_centre():
    return X0 + (COL + 0.5) * CELL, Y1 - (ROW + 0.5) * CELL


@pytest.fixture(scope="module")
def server(request, tmp_path_factory):
    s = server_with_users(request, pat="planner")
    return s


@pytest.fixture(scope="module")
def terrain(server, tmp_path_factory):
    """Uploaded through the API: a flat plain with a rock of 3 × 3 cells, and its ortho, prepared."""
    z = np.full((CELLS, CELLS), BASE, np.float32)
    z[ROW - 1:ROW + 2, COL - 1:COL + 2] = ROCK
    # A dark plain with a faint gradient (so it is an image, not a constant), the square on the rock.
    steps = (np.arange(CELLS * K) // 512).astype(np.uint8)
    ortho = steps[:, None] + steps[None, :] + np.uint8(DARK)
    ortho[ROW * K:(ROW + 1) * K, COL * K:(COL + 1) * K] = BRIGHT
    record = upload_utm_terrain(server, tmp_path_factory.mktemp("native-files"), "Rock field", z, ortho, CELL, (X0, Y1))
    assert "ortho" in record["tiles"]["layers"]
    with server.client() as c:
        r = c.post("/api/plans", json={"name": "Rock drive", "terrain_id": record["id"], "rover": "m2020"})
        assert r.status_code == 201, r.text
    return record


def fitted_screen(box, x, y):
    """Where world (x, y) is on the opened view: the terrain fitted into the box, centred."""
    side = CELLS * CELL
    scale = min(box["width"] / side, box["height"] / side)
    cx, cy = X0 + side / 2, Y1 - side / 2
    return box["x"] + box["width"] / 2 + (x - cx) * scale, box["y"] + box["height"] / 2 - (y - cy) * scale


def row_of_pixels(page, box, sx, sy, half=40):
    """The red channel of the overhead canvas along the screen row through (sx, sy), ±half pixels."""
    return page.evaluate("""([x, y, half]) => {
        const d = document.querySelector('canvas').getContext('2d').getImageData(x - half, y, 2 * half + 1, 1).data;
        return Array.from({length: 2 * half + 1}, (_, i) => d[4 * i]); }""",
                         [round(sx - box["x"]), round(sy - box["y"]), half])


def world_at(page, sx, sy):
    """The terrain coordinates the cursor readout gives for screen point (sx, sy)."""
    page.mouse.move(sx, sy)
    x, y = re.findall(r"-?\d+\.\d+", page.get_by_test_id("cursor-readout").inner_text())[:2]
    return float(x), float(y)


def screen_of(page, box, x, y):
    """Where world (x, y) is now on screen, from what the readout says at two points (after a zoom
    about the pointer the place under it has moved a little: each step anchors on where it was)."""
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    x0, y0 = world_at(page, cx, cy)
    x1, _ = world_at(page, cx + 100, cy)
    res = (x1 - x0) / 100
    return cx + (x - x0) / res, cy - (y - y0) / res, res


def bright_run(values):
    """How many pixels around the middle are closer to the square's brightness than to the plain's."""
    mid = len(values) // 2
    bright = [v > (DARK + BRIGHT) / 2 for v in values]
    if not bright[mid]:
        return 0
    lo = hi = mid
    while lo > 0 and bright[lo - 1]:
        lo -= 1
    while hi < len(values) - 1 and bright[hi + 1]:
        hi += 1
    return hi - lo + 1


def wheel_in(page, view, resolution, steps=12):
    """Zoom in with the wheel, one notch at a time, each until the view's move has ended (its
    ``data-resolution`` changed), until it shows ``resolution`` m per pixel (within 5 %), at most
    ``steps`` notches. A notch that does not move the view fails (after the wait's timeout)."""
    expect(view).to_have_attribute("data-resolution", re.compile(r"\d"))
    for _ in range(steps):
        before = view.get_attribute("data-resolution")
        if float(before) <= resolution * 1.05:
            return
        page.mouse.wheel(0, -400)
        page.wait_for_function("before => document.querySelector('[data-testid=overhead-view]').dataset.resolution"
                               " !== before", arg=before)


def test_zoomed_to_native_resolution_the_square_shows_and_a_hazard_on_it_has_the_rocks_height(server, terrain, browser):
    page = browser.new_page(viewport={"width": 1300, "height": 900})
    queries = []
    page.on("request", lambda r: queries.append(r.url) if re.search(r"/api/terrains/\d+/height\?", r.url) else None)
    open_plan(page, server, "pat", "Rock drive")
    view = page.get_by_test_id("overhead-view")
    expect(view).to_have_attribute("data-ready", "true", timeout=30_000)
    overhead = page.get_by_role("img", name="Overhead view of the terrain")
    box = overhead.bounding_box()
    x, y = rock_centre()
    sx, sy = fitted_screen(box, x, y)
    # Whole terrain: 409.6 m in a few hundred pixels, the square (0.4 m) is well below one pixel.
    assert bright_run(row_of_pixels(page, box, sx, sy)) == 0
    page.mouse.move(sx, sy)
    wheel_in(page, view, CELL / K / 4)  # the wheel zooms about the pointer, so the square stays under it
    sx, sy, res = screen_of(page, box, x, y)
    assert res == pytest.approx(CELL / K / 4, rel=0.05)  # the deepest zoom: 4 screen pixels per ortho pixel
    deadline = time.monotonic() + 20
    while True:  # until the finest tiles have arrived
        run = bright_run(row_of_pixels(page, box, sx, sy))
        if 14 <= run <= 18 or time.monotonic() > deadline:
            break
        page.wait_for_timeout(250)
    screenshot(view, "overhead-native")
    values = row_of_pixels(page, box, sx, sy)
    # 4 ortho pixels at 4 screen pixels each: 16 wide, with the plain dark on both sides.
    assert 14 <= bright_run(values) <= 18, values
    assert max(values[:16]) < 120 and max(values[-16:]) < 120, values
    readout = page.get_by_test_id("cursor-readout")
    page.mouse.move(sx + 1, sy)
    expect(readout).to_contain_text(f"z {ROCK:.2f} m")

    page.get_by_role("button", name="Add hazard").click()
    queries.clear()
    page.mouse.click(sx, sy)
    dialog = page.get_by_role("dialog", name="Hazard")
    expect(dialog).to_be_visible()
    assert abs(float(dialog.get_by_label("X (m)").input_value()) - x) < 0.1
    assert abs(float(dialog.get_by_label("Y (m)").input_value()) - y) < 0.1
    expect(dialog.get_by_label("Height (m)")).to_have_value(f"{ROCK:.2f}")  # the rock's top, not the plain's
    asked = [float(re.search(r"[?&]x=([-\d.e]+)", q).group(1)) for q in queries]
    assert any(abs(a - x) < 0.1 for a in asked), queries  # the height came from the point query there
    dialog.get_by_label("Radius (m)").fill("0.6")
    dialog.get_by_label("Comment").fill("bright rock")
    dialog.get_by_role("button", name="Save").click()
    expect(dialog).to_be_hidden()
    with server.client() as c:
        plan = next(p for p in c.get("/api/plans").json() if p["name"] == "Rock drive")
        hazards = c.get(f"/api/plans/{plan['id']}/hazards").json()
    assert len(hazards) == 1 and hazards[0]["z"] == pytest.approx(ROCK, abs=0.005)
    page.close()
