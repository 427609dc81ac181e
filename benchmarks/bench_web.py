"""Web benchmark (`make bench`): the app in headless Chromium (Playwright, the Debian chromium),
against a real server on loopback, viewport 1600x1000. Three figures:

1. Plan open -> first frame, on a 200 m synthetic terrain at 0.1 m cells (2000² cells) with a 200 m
   path at the default 5 cm step (4,000 samples) and 10 hazards. After one unmeasured warm-up
   open, the plan is opened 7 times in a fresh document (plan list, then the plan's address and a
   reload); per open we read the app's `wits:plan-open` measure (overhead view drawn with its data)
   and the `wits:scene-first-frame` mark minus the `wits:plan-open-start` mark (3D view drawn with
   terrain and rover). Medians; target < 2 s.
2. Drag a waypoint -> recoloured path, on that plan: the middle waypoint is dragged in the overhead
   view in 40 small mouse moves ~40 ms apart. The app's `wits:edit-recoloured` measures (mouse
   move -> the answer of POST /api/simulate drawn) give count, median and p95; target median
   < 100 ms. Baseline: the same POST /api/simulate body (captured from the browser) sent 20 times
   from Python, median, so the difference is the browser's share (request, parsing, drawing).
3. Orbit the 3D view: a continuous left-button drag across the 3D canvas for 4 s on a 1024²
   terrain (102.4 m at 0.1 m), one pointer move per display frame, dispatched in the page. The
   app renders on demand and counts frames in `data-frames`;
   fps = frames / seconds between the first and last frame of the drag (timed in the page), and
   the median time between frames; target >= 30 fps. Baseline: the same orbit on a
   256² terrain (25.6 m), so the difference is what the terrain size costs; and the 1024² orbit
   with the rover close-up folded away (its inset over the canvas costs frames). The WebGL renderer
   is printed: headless Chromium without a GPU draws with SwiftShader, on the CPU.

The overhead view keeps the fit it made when it first drew, even if its canvas grows later, so the
waypoint's screen position is checked against the app's cursor readout (and taken from it).
"""
from __future__ import annotations

import math
import re
import statistics
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "e2e"))

from browser import launch  # noqa: E402
from playwright.sync_api import expect, sync_playwright  # noqa: E402
from page_orbit import orbit_in_page  # noqa: E402
from server import Server  # noqa: E402
from ui import PASSWORD, log_in  # noqa: E402

VIEWPORT = {"width": 1600, "height": 1000}
OPENS, DRAG_STEPS, DRAG_PX, ORBIT_S = 7, 40, 2.0, 4.0


def pct(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


def check(r, status=200):
    assert r.status_code == status, f"{r.request.method} {r.request.url}: {r.status_code} {r.text}"
    return r.json()


def route(size, length):
    """A zig-zag of 4 equal legs (5 waypoints) across the middle of a size x size terrain, ``length`` long."""
    leg = length / 4
    assert 3.2 * leg < size, "the route does not fit"
    x0 = size / 2 - 1.6 * leg
    return [{"x": round(x0 + 0.8 * leg * i, 4), "y": round(size / 2 + (0.3 if i % 2 else -0.3) * leg, 4)}
            for i in range(5)]


def make_plan(c, name, seed, size_m, length, hazards):
    """A synthetic terrain, a plan on it with a path of ``length`` metres and ``hazards`` on the path."""
    terrain = check(c.post("/api/terrains/synthetic",
                           json={"seed": seed, "size_m": size_m, "cell_size": 0.1, "name": name}), 201)
    plan = check(c.post("/api/plans", json={"name": name, "terrain_id": terrain["id"], "rover": "m2020"}), 201)
    pid, waypoints = plan["id"], route(size_m, length)
    rev = check(c.put(f"/api/plans/{pid}/waypoints",
                      json={"waypoints": waypoints, "revision": plan["revision"]}))["revision"]
    for i in range(hazards):  # spread along the legs, alternately on the path and 2 m beside it
        a, b = waypoints[i % (len(waypoints) - 1)], waypoints[i % (len(waypoints) - 1) + 1]
        t = (i // (len(waypoints) - 1) + 1) / (hazards // (len(waypoints) - 1) + 2)
        x, y = a["x"] + t * (b["x"] - a["x"]), a["y"] + t * (b["y"] - a["y"]) + (2 if i % 2 else 0)
        rev = check(c.post(f"/api/plans/{pid}/hazards",
                           json={"x": x, "y": y, "radius": 1.0, "comment": f"rock {i}", "revision": rev}),
                    201)["revision"]
    info = check(c.get(f"/api/terrains/{terrain['id']}"))["info"]
    assert info["shape"] == [round(size_m / 0.1)] * 2, info["shape"]
    return pid, waypoints, info["bounds"]


def open_fresh(page, url, pid):
    page.goto(f"{url}/#/")
    expect(page.get_by_role("link").first).to_be_visible()
    page.goto(f"{url}/#/plans/{pid}")
    page.reload()
    page.evaluate("scrollTo(0, 0)")
    expect(page.get_by_test_id("overhead-view")).to_have_attribute("data-ready", "true", timeout=60_000)
    expect(page.get_by_test_id("scene-3d")).to_have_attribute("data-ready", "true", timeout=60_000)


def open_times(page):
    """The latest plan open, in seconds: (overhead drawn, 3D first frame, 3D first frame from the
    navigation's start), from the app's ``wits:*`` user-timing entries."""
    t = page.evaluate("""() => {
        const one = (name, type) => performance.getEntriesByName(name, type).at(-1);
        return [one("wits:plan-open", "measure").duration, one("wits:plan-open-start", "mark").startTime,
                one("wits:scene-first-frame", "mark").startTime]; }""")
    return t[0] / 1e3, (t[2] - t[1]) / 1e3, t[2] / 1e3


def bench_open(page, url, pid):
    log_in(page, "bench")
    open_fresh(page, url, pid)  # warm-up: the server's first simulation, the browser's caches
    overhead, scene, nav = [], [], []
    for _ in range(OPENS):
        open_fresh(page, url, pid)
        o, s, n = open_times(page)
        overhead.append(o)
        scene.append(s)
        nav.append(n)
    size = page.evaluate("(c => `${c.width}x${c.height}`)(document.querySelector('[data-testid=scene-3d] canvas'))")
    print(f"plan open (200 m terrain at 0.1 m, 200 m path at 5 cm, 10 hazards; 3D canvas {size} px), "
          f"median of {OPENS}:")
    print(f"  overhead view drawn     {statistics.median(overhead):6.2f} s   (max {max(overhead):.2f} s; target < 2 s)")
    print(f"  3D view first frame     {statistics.median(scene):6.2f} s   (max {max(scene):.2f} s; target < 2 s)")
    print(f"  3D first frame from navigation start {statistics.median(nav):.2f} s (includes loading the app)")


def readout_at(page, sx, sy):
    """Move the pointer to (sx, sy) and read the world (x, y) the overhead view's cursor readout shows."""
    page.mouse.move(sx, sy)
    return [float(v) for v in re.findall(r"-?\d+\.\d+", page.get_by_test_id("cursor-readout").inner_text())[:2]]


def bench_drag(page, client, pid, waypoints, bounds):
    index = len(waypoints) // 2
    wx, wy = waypoints[index]["x"], waypoints[index]["y"]
    canvas = page.locator("[data-testid=overhead-view] canvas")
    box = canvas.bounding_box()
    x0, y0, x1, y1 = bounds  # the first fit: terrain bounds centred in the canvas, world y up
    scale = min(box["width"] / (x1 - x0), box["height"] / (y1 - y0))
    ox, oy = (x0 + x1) / 2 - box["width"] / 2 / scale, (y0 + y1) / 2 + box["height"] / 2 / scale
    # The view keeps its first fit when the canvas is resized later: check it with the cursor
    # readout at two canvas points in the window, and take the app's frame from there if it differs.
    top = max(0.0, -box["y"]) + 20
    (ax, ay), (bx, by) = readout_at(page, box["x"] + 20, box["y"] + top), \
        readout_at(page, box["x"] + box["width"] - 20, box["y"] + top + 300)
    seen = ((box["width"] - 40) / (bx - ax), ax - 20 / ((box["width"] - 40) / (bx - ax)))
    seen = (seen[0], seen[1], ay + top / seen[0])
    if max(abs(seen[0] - scale) * (x1 - x0), abs(seen[1] - ox) * scale, abs(seen[2] - oy) * scale) > 2:
        print(f"  (!) overhead view not fitted to its {box['width']:.0f}x{box['height']:.0f} px canvas: "
              f"waypoint {index} is {abs(seen[2] - oy) * scale:.0f} px off the fitted position")
        scale, ox, oy = seen
    lx, ly = (wx - ox) * scale, (oy - wy) * scale  # canvas pixels; scroll them into the window
    page.evaluate(f"scrollBy(0, {box['y'] + ly - VIEWPORT['height'] / 2})")
    box = canvas.bounding_box()

    def world(sx, sy):
        return (sx - box["x"]) / scale + ox, oy - (sy - box["y"]) / scale

    sx, sy = box["x"] + lx, box["y"] + ly
    at = readout_at(page, sx, sy)
    assert math.dist(at, (wx, wy)) < 8 / scale, f"pointer meant at waypoint {index} ({wx}, {wy}) is at {at}"
    bodies = []
    page.on("request", lambda r: r.url.endswith("/api/simulate") and bodies.append(r.post_data))
    page.evaluate("performance.clearMeasures('wits:edit-recoloured')")
    page.mouse.down()
    for i in range(1, DRAG_STEPS + 1):
        page.mouse.move(sx + i * DRAG_PX, sy + i * DRAG_PX * 0.5)
        page.wait_for_timeout(40)
    page.mouse.up()
    page.wait_for_timeout(1000)  # answers still on their way are dropped; the saved plan follows
    times = [d / 1e3 for d in page.evaluate(
        "performance.getEntriesByName('wits:edit-recoloured').map((m) => m.duration)")]
    drop = world(sx + DRAG_STEPS * DRAG_PX, sy + DRAG_STEPS * DRAG_PX * 0.5)
    deadline = time.monotonic() + 10
    while True:  # the drop is saved through PUT /waypoints: wait for it to arrive
        moved = check(client.get(f"/api/plans/{pid}/waypoints"))["waypoints"][index]
        if math.dist((moved["x"], moved["y"]), drop) < 1.0 or time.monotonic() > deadline:
            break
        time.sleep(0.1)
    assert math.dist((moved["x"], moved["y"]), drop) < 1.0, \
        f"the drag did not move waypoint {index} to {drop}: it is at {moved}"
    assert times and bodies, f"no recolouring measured ({len(bodies)} simulate requests)"
    client.post("/api/simulate", content=bodies[-1], headers={"Content-Type": "application/json"})
    http = []
    for _ in range(20):
        t0 = time.perf_counter()
        check(client.post("/api/simulate", content=bodies[-1], headers={"Content-Type": "application/json"}))
        http.append(time.perf_counter() - t0)
    base = statistics.median(http)
    print(f"drag a waypoint -> recoloured path ({DRAG_STEPS} moves, {len(bodies)} simulate requests, "
          f"{len(times)} recolourings):")
    print(f"  mouse move -> recoloured median {statistics.median(times) * 1e3:6.1f} ms, "
          f"p95 {pct(times, 0.95) * 1e3:.1f} ms   (target median < 100 ms)")
    print(f"  baseline POST /api/simulate, same body, from Python: median {base * 1e3:.1f} ms "
          f"(the browser adds {(statistics.median(times) - base) * 1e3:.1f} ms)")


def orbit(page, url, pid, fold=False):
    """Frames rendered per second during a continuous orbit of ORBIT_S seconds, and the median
    time between frames (from the changes of `data-frames`, timed in the page).

    The drag is driven from inside the page, one pointer move per display frame: Playwright's own
    mouse moves wait for a round trip each and arrive at ~30 a second on this machine, which
    would measure the test driver, not the app's rendering."""
    open_fresh(page, url, pid)
    if fold:
        page.get_by_role("button", name="Hide close-up").click()
    page.wait_for_timeout(500)  # let the loading frames settle
    return orbit_in_page(page, ORBIT_S)[:3]


@contextmanager
def bench_browser():
    """A real server in a temporary data folder with the planner "bench": (server, an admin client,
    a page of headless Chromium at VIEWPORT, on the app)."""
    with tempfile.TemporaryDirectory() as data:
        server = Server(data)
        try:
            with server.client() as c, sync_playwright() as p:
                check(c.post("/api/users", json={"username": "bench", "password": PASSWORD, "role": "planner"}), 201)
                browser = launch(p)
                try:
                    page = browser.new_page(viewport=VIEWPORT)
                    page.goto(server.url)
                    yield server, c, page
                finally:
                    browser.close()
        finally:
            server.stop()


def main():
    with bench_browser() as (server, c, page):
        pid, waypoints, bounds = make_plan(c, "Open 200 m", 7, 200, 200, 10)
        big = make_plan(c, "Orbit 1024", 8, 102.4, 60, 0)[0]
        small = make_plan(c, "Orbit 256", 9, 25.6, 15, 0)[0]
        gl = page.evaluate("""() => { const gl = document.createElement("canvas").getContext("webgl2");
            const info = gl && gl.getExtension("WEBGL_debug_renderer_info");
            return gl ? gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER) : "none"; }""")
        bench_open(page, server.url, pid)
        bench_drag(page, c, pid, waypoints, bounds)
        print(f"orbit the 3D view, {ORBIT_S:.0f} s left-button drag (WebGL: {gl}):")
        for label, plan, fold in (("1024² terrain", big, False), ("baseline 256²", small, False),
                                  ("1024², close-up folded", big, True)):
            fps, gap, size = orbit(page, server.url, plan, fold)
            print(f"  {label}  {fps:6.1f} fps, median {gap:5.1f} ms between frames ({size} px canvas)"
                  + ("   (target >= 30 fps)" if plan == big and not fold else ""))


if __name__ == "__main__":
    main()
