"""The telescience loop's second half in the browser (issue 25 items 5-7): a planner approves a short plan,
sends it, watches the drive job until done, sees the executed track on the overhead view, the ghost rover
in 3D, the residual summary and plots, then Continues from here onto a new plan that starts at the drive's
end. And a drive that ended left of its plan is drawn left of the path (pixels of the overhead canvas)."""
import re

import numpy as np
import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeout
from playwright.sync_api import expect

import ui
from ui import eventually, server_with_users

SIZES = [(1280, 720), (1920, 1080), (2560, 1440)]


@pytest.fixture(scope="module")
def server(request):
    return server_with_users(request, dex="planner")


def drives_of(server, plan_id):
    with server.client() as c:
        return c.get(f"/api/plans/{plan_id}/drives").json()


def overhead_image(page):
    """The overhead view's canvas (OpenLayers composes every layer into it) as (rows, cols, 4) RGBA."""
    return ui.canvas_image(page, "overhead-view")


def map_still(page, frames=10):
    """Until the overhead view has drawn no new frame (``data-frames``) for ``frames`` animation frames."""
    ui.view_still(page, "overhead-view", frames)


def zoom_on_drive(page, steps):
    """Bring the drawn path and track to the overhead view's centre (a drag from an empty spot) and zoom in
    ``steps`` times (2x each, the + key), as a rover scientist does to read the track against the path."""
    img = overhead_image(page)
    rows, cols = np.nonzero(violet(img) | green(img))
    assert len(rows), "neither the path nor the track is drawn"
    canvas = page.locator("[data-testid=overhead-view] canvas").first.bounding_box()
    ratio = float(page.evaluate("devicePixelRatio"))
    dx, dy = canvas["width"] / 2 - cols.mean() / ratio, canvas["height"] / 2 - rows.mean() / ratio
    start = (canvas["x"] + canvas["width"] * 0.2, canvas["y"] + canvas["height"] * 0.6)  # nothing drawn there
    page.mouse.move(*start)
    page.mouse.down()
    page.mouse.move(start[0] + dx, start[1] + dy, steps=5)
    # Held still until the map has drawn no new frame for 10 animation frames: released then, OpenLayers'
    # kinetic panning (from the moves of its last 100 ms) does not carry the map on past the drive.
    map_still(page)
    page.mouse.up()
    view = page.get_by_test_id("overhead-view")
    start_res = float(view.get_attribute("data-resolution"))
    page.get_by_role("img", name="Overhead view of the terrain").focus()
    for _ in range(steps):  # one step at a time, each to its end (a key pressed during an animation is lost)
        before = float(view.get_attribute("data-resolution"))
        page.keyboard.press("+")
        try:
            page.wait_for_function("(r) => Number(document.querySelector('[data-testid=overhead-view]')"
                                   ".dataset.resolution) < r", arg=before * 0.9, timeout=5_000)
        except PlaywrightTimeout:
            break  # the finest zoom
    assert float(view.get_attribute("data-resolution")) < start_res / 3


def violet(img):  # the executed track, #e040fb
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (r > 170) & (g < 120) & (b > 200)


def green(img):  # a safe span of the planned path, #2ecc40
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (g > 160) & (r < 110) & (b < 120)


def test_approve_send_watch_compare_and_continue(browser, server):
    page, plan = ui.open_fresh(browser, server, "dex", "Drive loop plan", [(40, 40), (40, 43)], viewport=(1280, 720))
    status = page.get_by_role("region", name="Status")
    revision = plan["revision"]
    status.get_by_role("button", name=f"Approve revision {revision}").click()
    expect(status.get_by_role("status", name="Plan status")).to_have_text(f"Approved r{revision} by dex")
    status.get_by_role("button", name=f"Send revision {revision} to the rover").click()

    # The drive job's progress in the Drives panel, until the drive arrives (live) and is selected.
    drives = page.get_by_role("region", name="Drives")
    drives.scroll_into_view_if_needed()
    expect(drives.get_by_role("status", name="Drive job")).to_contain_text("driving", timeout=60_000)
    row = drives.get_by_role("list", name="Executed drives").get_by_role("button")
    expect(row).to_have_count(1, timeout=180_000)
    expect(status.get_by_role("status", name="Plan status")).to_have_text(f"Executed r{revision}")
    expect(row).to_have_attribute("aria-pressed", "true")
    expect(row).to_contain_text("simulation")
    drive = drives_of(server, plan["id"])[0]

    # The comparison: the summary table (every residual, units) and the residual plots over distance.
    table = drives.get_by_role("table", name="Residual summary")
    expect(table.get_by_role("row")).to_have_count(10)
    expect(table).to_contain_text("cross-track")
    expect(table.get_by_role("row", name=re.compile("^along-track"))).to_contain_text(re.compile(r"\d\.\d\d m"))
    expect(drives.get_by_label("Final position error")).to_contain_text(re.compile(r"\d\.\d\d m \(\d\.\d\d m (short|beyond)"))
    for title in ("Position residual", "Attitude residual", "Linkage residual"):
        expect(drives.get_by_role("figure", name=title).locator("canvas")).to_be_visible()
    expect(drives.get_by_label("Slip model")).not_to_have_text("Loading the slip model…")

    # The executed track on the overhead view, the predicted waypoints, and the ghost rover in 3D.
    overhead = page.get_by_test_id("overhead-view")
    expect(overhead).to_have_attribute("data-executed-points", re.compile(r"^[1-9]\d+$"))
    expect(overhead).to_have_attribute("data-predicted", "2")
    expect(overhead.get_by_role("list", name="Map legend")).to_contain_text("executed")
    scene = page.get_by_test_id("scene-3d")
    expect(scene).to_have_attribute("data-ghost", "shown")
    page.get_by_role("slider", name="Playback position").fill("3")
    ghost = scene.get_attribute("data-ghost-pose")
    x, y, _heading = (float(v) for v in ghost.split(","))
    assert abs(x - drive["end"]["x"]) < 0.3 and abs(y - drive["end"]["y"]) < 0.3, (ghost, drive["end"])

    # Closer in, where a rover scientist reads the track against the path.
    zoom_on_drive(page, 3)
    ui.ARTIFACTS.mkdir(exist_ok=True)
    for w, h in SIZES:
        page.set_viewport_size({"width": w, "height": h})
        drives.scroll_into_view_if_needed()
        ui.scene_still(page)
        page.screenshot(path=ui.ARTIFACTS / f"drive-loop-{w}x{h}.png")
        if w == 1920:  # the close-up (folded at 1280 x 720): the executed linkage over the planned one
            closeup = page.get_by_test_id("rover-closeup")
            closeup.get_by_role("button", name="Show close-up").click()
            expect(closeup.locator("[data-part=executed]")).to_have_count(2)
            expect(closeup.get_by_label("Executed angles")).to_contain_text(re.compile(r"rocker -?\d+\.\d° \(plan"))
            ui.screenshot(closeup, "drive-loop-closeup-1920x1080")
    page.set_viewport_size({"width": 1280, "height": 720})

    # Continue from here: a new plan whose first waypoint is where the drive ended.
    drives.get_by_role("button", name="Continue from here").click()
    expect(page).not_to_have_url(re.compile(rf"#/plans/{plan['id']}$"))
    expect(page.get_by_test_id("overhead-view")).to_be_visible()
    new_id = int(re.search(r"#/plans/(\d+)$", page.url).group(1))
    assert new_id != plan["id"]
    expect(page.get_by_label("Waypoint 1 X (m)")).to_have_value(re.compile(rf"^{drive['end']['x']:.1f}"))
    with server.client() as c:
        new = c.get(f"/api/plans/{new_id}/state").json()
        assert abs(new["waypoints"][0]["x"] - drive["end"]["x"]) < 1e-3
        assert abs(new["waypoints"][0]["y"] - drive["end"]["y"]) < 1e-3
        assert abs((new["plan"]["settings"]["start_heading_deg"] - drive["end"]["heading_deg"] + 180) % 360 - 180) < 1e-3


def test_a_drive_that_ended_left_of_the_plan_is_drawn_left_of_the_path(browser, server):
    # Northward plan; the rover drifts west (its left) to 1.5 m off by 3 m and stays there.
    page, plan = ui.open_fresh(browser, server, "dex", "Drift left plan", [(60, 40), (60, 46)], viewport=(1280, 720))
    rows = ["t_s,x,y,heading_deg"]
    for i in range(61):
        y = 40 + 0.1 * i
        rows.append(f"{i * 0.5},{60 - min(1.5, 0.5 * (y - 40)):.4f},{y:.4f},{(-9.5 if y < 43 else 0.0) % 360:.2f}")
    with server.client() as c:
        r = c.post(f"/api/plans/{plan['id']}/drives", files={"file": ("drift.csv", "\n".join(rows) + "\n", "text/csv")},
                   data={"sol": "7", "source": "field test"})
        assert r.status_code == 201, r.text
    drives = page.get_by_role("region", name="Drives")
    expect(drives.get_by_role("list", name="Executed drives").get_by_role("button")).to_have_count(1)
    expect(drives.get_by_label("Final position error")).to_contain_text("1.50 m left")
    overhead = page.get_by_test_id("overhead-view")
    expect(overhead).to_have_attribute("data-executed-points", "61")
    # The traverse lists it by plan and sol (and the toggle hides it).
    expect(overhead).to_have_attribute("data-traverse", re.compile(r"^[1-9]"))
    page.wait_for_function("() => document.querySelector('[data-testid=overhead-view]').dataset.renderComplete > 0")
    # Three zoom steps in (8x) over the drive: 1.5 m is then tens of pixels, not the width of the lines.
    zoom_on_drive(page, 3)
    res = float(overhead.get_attribute("data-resolution"))

    def offsets():
        img = overhead_image(page)
        v, g = violet(img), green(img)
        out = []
        for row in range(img.shape[0]):
            vc, gc = np.flatnonzero(v[row]), np.flatnonzero(g[row])
            if len(vc) and len(gc):
                out.append(gc.mean() - vc.mean())  # > 0: the track is west (left on a north-up map) of the path
        return out

    found = eventually(offsets, lambda o: len(o) > 5, timeout=20)
    ui.screenshot(page.get_by_test_id("overhead-view"), "drive-left-of-plan-overhead-1280x720")
    assert len(found) > 5, "the executed track and the path are not both drawn"
    # The last rows (the north end) are where the drive is 1.5 m west of the path.
    pixel = float(page.evaluate("devicePixelRatio"))
    top = np.median(found[: max(3, len(found) // 4)])
    assert top > 0, f"the track is drawn east of the path ({top:.1f} px)"
    assert abs(top - 1.5 / res * pixel) < 0.4 * 1.5 / res * pixel, (top, 1.5 / res * pixel)
    page.get_by_role("button", name="Traverse").click()
    expect(overhead).to_have_attribute("data-traverse-shown", "false")

    # The ghost rover at the end of the plan stands where the drive ended: 1.5 m west of the plan's end.
    scene = page.get_by_test_id("scene-3d")
    page.get_by_role("slider", name="Playback position").fill("6")
    expect(scene).to_have_attribute("data-ghost-pose", re.compile(r"^58\.5\d*,4[56]\."))
    drives.scroll_into_view_if_needed()
    ui.screenshot(drives, "drive-left-of-plan-panel-1280x720")
