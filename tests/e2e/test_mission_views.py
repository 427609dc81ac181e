"""The web app on a mission-scale terrain with a short route (issue 24 §2): a terrain far larger than
the route, half as wide as it is tall like the 8 × 16 km HiRISE-class set of benchmarks/mission_data.py
(here 1 × 2 km: a DEM of 2 m cells and an ortho of 0.5 m, so it prepares in seconds), and a 60 m
drive in its middle, opened at 1280 × 720.

- The overhead view opens framed on the route (the whole terrain would draw it 5 px wide), and zooms
  out to the whole terrain from there.
- Zoomed out, the map beyond the terrain's east edge is not black: zoom 0 is one tile of 2 km a side
  over a 1 km wide terrain, and as JPEG (no alpha) its east half painted black over the map.
- The 3D view refines the ground where it looks zoom by zoom as its tiles arrive: before, the
  coarsest tile (8 m a texel here, 64 m on the mission set) stood in for the whole view until every
  chunk had arrived; and a ring marks the rover, a few pixels at this framing.
"""
import re

import numpy as np
import pytest
from playwright.sync_api import expect

from ui import open_plan, screenshot, server_with_users, upload_utm_terrain

CELL, K = 2.0, 4                 # DEM cell (m); ortho pixels per DEM cell a side: 0.5 m
COLS, ROWS = 512, 1024           # 1024 m east-west, 2048 m north-south
X0, Y1 = 600000.0, 4002048.0     # north-west corner (UTM 11N)
EAST, SOUTH = X0 + COLS * CELL, Y1 - ROWS * CELL
MID = (X0 + COLS * CELL / 2, Y1 - ROWS * CELL / 2)
ROUTE = [(MID[0] - 30, MID[1] - 5), (MID[0], MID[1] + 5), (MID[0] + 30, MID[1] - 5)]
PLAN = "Mission-scale drive"
VIEWPORT = {"width": 1280, "height": 720}


@pytest.fixture(scope="module")
def server(request):
    return server_with_users(request, mia="planner")


@pytest.fixture(scope="module")
def plan(server, tmp_path_factory):
    """A gently rolling DEM and a textured ortho uploaded through the API and prepared; the plan on it."""
    yy, xx = np.mgrid[0:ROWS, 0:COLS].astype(np.float32)
    z = 20 + 3 * np.sin(xx / 40) * np.cos(yy / 55)
    # Grey squares of 16 m between 90 and 170, never black, and the fine grain of a surface.
    r, c = np.mgrid[0:ROWS * K, 0:COLS * K]
    ortho = (90 + 80 * (((r // 32) + (c // 32)) % 2) + (r * 7 + c * 13) % 11).astype(np.uint8)
    record = upload_utm_terrain(server, tmp_path_factory.mktemp("mission-scale"), "Wide field", z, ortho, CELL, (X0, Y1))
    assert record["tiles"]["formats"]["ortho"] == "jpg"
    with server.client() as c:
        p = c.post("/api/plans", json={"name": PLAN, "terrain_id": record["id"], "rover": "m2020"}).json()
        r = c.put(f"/api/plans/{p['id']}/waypoints",
                  json={"waypoints": [{"x": x, "y": y} for x, y in ROUTE], "revision": p["revision"]})
        assert r.status_code == 200, r.text
    return p


def opened(browser, server, init_script=None, latency_ms=0):
    page = browser.new_page(viewport=VIEWPORT)
    if init_script:
        page.add_init_script(init_script)
    if latency_ms:  # every answer this late, as over a long link (Chromium's own network emulation)
        cdp = page.context.new_cdp_session(page)
        cdp.send("Network.enable")
        cdp.send("Network.emulateNetworkConditions", {"offline": False, "latency": latency_ms,
                                                      "downloadThroughput": -1, "uploadThroughput": -1})
    open_plan(page, server, "mia", PLAN)
    overhead = page.get_by_role("img", name="Overhead view of the terrain")
    expect(page.get_by_test_id("overhead-view")).to_have_attribute("data-ready", "true", timeout=60_000)
    return page, overhead


def resolution(page) -> float:
    return float(page.get_by_test_id("overhead-view").get_attribute("data-resolution"))


def zoom_out_to_the_whole_terrain(page, overhead, whole: float) -> None:
    """Press - on the map until it shows the whole terrain (each press one zoom level, once the last one ended)."""
    overhead.focus()
    for _ in range(12):
        before = resolution(page)
        if before >= whole:
            return
        page.keyboard.press("-")
        page.wait_for_function("before => Number(document.querySelector('[data-testid=overhead-view]').dataset.resolution)"
                               " > before", arg=before)
    raise AssertionError(f"not zoomed out to the whole terrain: {resolution(page)} m/px, {whole} wanted")


def test_the_overhead_view_opens_on_the_route_and_zooms_out_to_the_whole_terrain(server, plan, browser):
    page, overhead = opened(browser, server)
    box = overhead.bounding_box()
    whole = max(COLS * CELL / box["width"], ROWS * CELL / box["height"])  # the whole terrain fitted
    res = resolution(page)
    # The route's 60 m across most of the view, not 60 / whole = 5 pixels of it.
    assert 60 / whole < 10
    span = 60 / res
    assert 0.6 * box["width"] <= span <= box["width"], (span, box["width"])
    assert res < whole / 20, (res, whole)
    screenshot(page, "mission-scale-overhead-1280x720")
    zoom_out_to_the_whole_terrain(page, overhead, whole)
    assert resolution(page) >= whole


def test_beyond_the_terrains_east_edge_the_overhead_view_is_not_painted_black(server, plan, browser):
    page, overhead = opened(browser, server)
    box = overhead.bounding_box()
    whole = max(COLS * CELL / box["width"], ROWS * CELL / box["height"])
    zoom_out_to_the_whole_terrain(page, overhead, whole)
    view = page.get_by_test_id("overhead-view")
    expect(view).to_have_attribute("data-tiles-loading", "0")
    page.wait_for_function("() => document.querySelector('[data-testid=overhead-view] canvas')")
    res = resolution(page)
    assert res > 5.7, res  # zoom 0 (8 m a pixel) drawn, whose tile reaches 1 km beyond the east edge
    # Keyboard zooms keep the centre: the route's frame, the terrain's middle in x.
    edge = box["width"] / 2 + (EAST - MID[0]) / res
    assert edge + 20 < box["width"], (edge, box["width"])
    rows = [round(box["height"] * f) for f in (0.3, 0.5, 0.7)]
    pixels = page.evaluate("""([x0, x1, rows, inside]) => {
        const canvas = document.querySelector('[data-testid=overhead-view] canvas');
        const ctx = canvas.getContext('2d'), k = canvas.width / canvas.getBoundingClientRect().width;
        const at = (x, y) => Array.from(ctx.getImageData(Math.round(x * k), Math.round(y * k), 1, 1).data);
        const out = { beyond: [], inside: [] };
        for (const y of rows) {
          for (let x = x0; x < x1; x += 7) out.beyond.push(at(x, y));
          out.inside.push(at(inside, y));
        }
        return out; }""", [edge + 4, box["width"] - 2, rows, edge - 6])
    black = [p for p in pixels["beyond"] if p[3] > 0 and max(p[:3]) < 20]
    assert pixels["beyond"] and black == [], black[:5]
    assert all(p[3] == 255 and max(p[:3]) >= 60 for p in pixels["inside"]), pixels["inside"]  # the ortho itself


# Every display frame from the page's start, the 3D view's texel at the camera's target when it changed.
TEXELS = """(() => {
  window.__texels = [];
  const look = () => {
    const d = document.querySelector('[data-testid=scene-3d]')?.dataset;
    const t = d && d.texelAtTarget;
    if (t && t !== window.__texels.at(-1)?.texel)
      window.__texels.push({ texel: t, pixel: d.pixelAtTarget, complete: d.complete });
    requestAnimationFrame(look);
  };
  requestAnimationFrame(look);
})()"""


def test_the_3d_view_refines_the_ground_where_it_looks_zoom_by_zoom(server, plan, browser):
    # The tiles 100 ms late each: they then arrive over many frames whatever the machine's speed. On the
    # quiet machine every tile could come at once, the finest one in the frame that completed the view,
    # and the order this test is about was not there to see (it failed so in a warm run, 24 December).
    page, _ = opened(browser, server, TEXELS, latency_ms=100)
    scene = page.get_by_test_id("scene-3d")
    expect(scene).to_have_attribute("data-complete", "true", timeout=90_000)
    seen = page.evaluate("window.__texels")
    texels = [float(s["texel"]) for s in seen]
    assert texels == sorted(texels, reverse=True), seen  # never coarser again
    assert texels[-1] <= max(0.5, float(seen[-1]["pixel"])), seen
    # Sharper where the camera looks while the rest still loads: before, the coarsest tile stood in
    # there until every chunk was drawn. Not necessarily the finest one: it may come in the very frame
    # that completes the view (a fresh-clone run, 25 December: 8, 4, 2, 1 before, 0.5 with the last chunk).
    assert any(s["complete"] == "false" for s in seen[1:]), seen
    # The 3 m rover is some 15 pixels at this framing: a ring shows where it is.
    expect(scene).to_have_attribute("data-rover-marked", "true")
    screenshot(scene, "mission-scale-3d-1280x720")


def test_the_waypoints_panel_shows_whole_projected_coordinates(server, plan, browser):
    """A UTM northing has seven digits before the point: the Waypoints panel showed "4001019." of it."""
    page, _overhead = opened(browser, server)
    field = page.get_by_label("Waypoint 1 Y (m)")
    expect(field).to_have_value(f"{ROUTE[0][1]:.2f}")
    fits = page.evaluate("""() => [...document.querySelectorAll('.waypoints input')].map(i => {
        const probe = document.createElement('span'), f = getComputedStyle(i);
        for (const k of ['fontFamily', 'fontSize', 'fontWeight', 'fontStyle', 'fontVariantNumeric', 'letterSpacing'])
          probe.style[k] = f[k];  // one by one: the shorthand is '' when it cannot say them all
        probe.textContent = i.value;
        document.body.append(probe);
        const text = probe.getBoundingClientRect().width;
        probe.remove();
        const s = getComputedStyle(i);
        const room = i.clientWidth - parseFloat(s.paddingLeft) - parseFloat(s.paddingRight);  // no spin buttons
        return [i.value, text, room];
    })""")
    assert fits and all(text <= room for _v, text, room in fits), fits
    field.scroll_into_view_if_needed()
    screenshot(page, "mission-waypoints-1280x720")
    page.close()
