"""Mission-scale browser benchmark (`make bench`, issue 11): the app in headless Chromium (Playwright,
the Debian chromium, viewport 1600x1000) against a real server on the HiRISE-class test set of
benchmarks/mission_data.py (DEM 8192 × 16384 at 1 m, ortho 32768 × 65536 at 0.25 m, JPEG COG).

The terrain is registered with ``wits terrain add`` into ``$WITS_BENCH_DIR/mission-web`` (default
/tmp/wits-bench/mission-web) once and reused by later runs (registration is timed by
benchmarks/bench_mission.py). A plan on it has a ~200 m zig-zag route and 4 hazards in the middle of
the terrain (the overhead view opens framed on it); a second plan on it without waypoints
("Mission overview") opens on the whole terrain, for the zoom and pan figures. Figures, each with its
target and a baseline of the same run:

1. Plan open -> first overhead frame (the app's ``wits:plan-open`` measure) and -> the 3D view's first
   frame (``wits:scene-first-frame`` minus ``wits:plan-open-start``): median of 5 opens in a fresh
   document after one warm-up. Target < 1 s. Baseline: the same on a 200 m synthetic terrain.
2. Zoom from the whole terrain to native resolution (1 screen pixel per 0.25 m ortho pixel): wheel
   steps dispatched in the page at the terrain's middle, one zoom level each (the last one the
   fraction left), 350 ms apart (OpenLayers gathers a wheel's events for 80 ms and animates 250 ms);
   time from the first step to the overhead view's next complete render at native resolution
   (``data-render-complete`` after OpenLayers' ``rendercomplete``, ``data-tiles-loading`` 0), and
   the tiles loaded on the way (``data-tiles-loaded``). Baseline: the gesture's own duration.
3. Panning at native resolution: a continuous left-button drag for 4 s, one pointer move per display
   frame dispatched in the page (a sweep of ±100 px at 300 px/s with a drift of 80 px/s across it,
   so new tiles keep coming); frames counted by the overhead view (``data-frames``, OpenLayers'
   ``postrender``); fps = frames / seconds between the first and last frame. Target >= 40 fps.
   Baseline: the same drag at the whole-terrain zoom.
4. Server memory: VmRSS and RssAnon of the server process (/proc/<pid>/status, sampled every 0.2 s)
   while 5 browser sessions (5 contexts, each logged in) zoomed to native resolution at different
   places drag across the terrain for 20 s at once; peak. Target < 1 GB. Baseline: the server
   before the sessions opened (after part 1-3).
5. The 3D view with the playback slider at the middle of the path: triangles drawn
   (``data-triangles``), chunks (``data-chunks``), the finest height zoom under the rover
   (``data-finest-zoom-under-rover``) against the terrain's ``height_zoom`` (the DEM's own cell size),
   and frames per second while orbiting for 4 s (as benchmarks/bench_web.py). Target >= 30 fps with
   the DEM's cell size under the rover. Baseline: the same orbit on the 200 m synthetic plan.
6. The first view at 1280 x 720 (issue 24): plan open -> the overhead view's first complete render
   (``wits:plan-open``: every tile of what it shows loaded; it opens framed on the route) and -> the
   3D view's texel at its camera target no coarser than a screen pixel there (or the ortho's own
   pixel), then -> every chunk in sight drawn (``wits:scene-first-frame``); median of 3 opens in a
   fresh page, with the screenshots under test-artifacts/. Baseline: the same on the 200 m plan.
"""
from __future__ import annotations

import os
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))
sys.path.insert(0, str(HERE.parent / "tests" / "e2e"))

import mission_data  # noqa: E402
from bench_mission import register  # noqa: E402
from bench_web import check, make_plan, open_fresh, open_times  # noqa: E402
from page_orbit import orbit_in_page  # noqa: E402
from browser import launch  # noqa: E402
from playwright.sync_api import expect, sync_playwright  # noqa: E402
from server import Server  # noqa: E402
from ui import PASSWORD, log_in  # noqa: E402

SCRATCH = Path(os.environ.get("WITS_BENCH_DIR", Path(tempfile.gettempdir()) / "wits-bench"))
VIEWPORT = {"width": 1600, "height": 1000}
OPENS, PAN_S, ORBIT_S, SESSIONS, SESSION_S = 5, 4.0, 4.0, 5, 20.0
STEP_MS = 350
PLAN = "Mission drive"
OVERVIEW = "Mission overview"
SMALL = {"width": 1280, "height": 720}

OVERHEAD = "[data-testid=overhead-view]"


def prepared_data_dir() -> Path:
    """``$WITS_BENCH_DIR/mission-web`` with the test set registered (once; reused by later runs)."""
    data = mission_data.ensure(log=print)
    data_dir = SCRATCH / "mission-web"
    marker = data_dir / "registered"
    if not marker.exists():
        if data_dir.exists():  # an interrupted registration: start again in a fresh folder
            import shutil
            shutil.rmtree(data_dir)
        data_dir.mkdir(parents=True)
        seconds = register(data, data_dir)
        marker.write_text(f"registered in {seconds:.0f} s\n")
        print(f"  (registered the test set into {data_dir} in {seconds:.0f} s)")
    else:
        print(f"  (reusing the test set registered in {data_dir})")
    return data_dir


def mission_plan(c) -> tuple[int, dict]:
    """The plan on the registered terrain (made once): a 200 m zig-zag of 5 waypoints around the
    terrain's middle and 4 hazards of 1 m on and beside it."""
    terrain = [t for t in check(c.get("/api/terrains")) if t["kind"] == "file"][0]
    assert terrain["status"] == "ready", terrain
    for plan in check(c.get("/api/plans")):
        if plan["name"] == PLAN and plan["terrain_id"] == terrain["id"]:
            return plan["id"], terrain
    x0, y0, x1, y1 = terrain["info"]["bounds"]
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    waypoints = [{"x": round(cx - 80 + 40 * i, 3), "y": round(cy + (15 if i % 2 else -15), 3)} for i in range(5)]
    plan = check(c.post("/api/plans", json={"name": PLAN, "terrain_id": terrain["id"], "rover": "m2020"}), 201)
    rev = check(c.put(f"/api/plans/{plan['id']}/waypoints",
                      json={"waypoints": waypoints, "revision": plan["revision"]}))["revision"]
    for i, (a, b) in enumerate(zip(waypoints, waypoints[1:])):
        x, y = (a["x"] + b["x"]) / 2, (a["y"] + b["y"]) / 2 + (3 if i % 2 else 0)
        rev = check(c.post(f"/api/plans/{plan['id']}/hazards",
                           json={"x": x, "y": y, "radius": 1.0, "comment": f"rock {i}", "revision": rev}),
                    201)["revision"]
    return plan["id"], terrain


def overview_plan(c, terrain) -> int:
    """A plan on the registered terrain without waypoints (made once): it opens on the whole terrain."""
    for plan in check(c.get("/api/plans")):
        if plan["name"] == OVERVIEW and plan["terrain_id"] == terrain["id"]:
            return plan["id"]
    return check(c.post("/api/plans", json={"name": OVERVIEW, "terrain_id": terrain["id"], "rover": "m2020"}), 201)["id"]


# From the page's start, each display frame: the 3D view's texel and screen pixel at its camera target
# (data-texel-at-target, data-pixel-at-target) when the texel changed, with the time.
TEXELS_JS = """(() => {
  window.__texels = [];
  const look = () => {
    const d = document.querySelector('[data-testid=scene-3d]')?.dataset;
    if (d && d.texelAtTarget && d.texelAtTarget !== window.__texels.at(-1)?.texel)
      window.__texels.push({ texel: d.texelAtTarget, pixel: d.pixelAtTarget, at: performance.now() });
    requestAnimationFrame(look);
  };
  requestAnimationFrame(look);
})()"""


def first_view(browser, url, pid, native: float, shot: str | None = None, opens: int = 3) -> dict:
    """Median seconds from the plan open to the overhead view's first complete render, to the 3D view's
    texel at its target no coarser than the screen pixel there (or ``native``), and to every chunk in
    sight drawn, at 1280 x 720 in a fresh page each time (after one warm-up open)."""
    context = browser.new_context(viewport=SMALL)
    context.add_init_script(TEXELS_JS)
    page = context.new_page()
    page.goto(url)
    log_in(page, "bench")
    expect(page.get_by_role("link").first).to_be_visible()
    times = {"overhead": [], "sharp": [], "complete": []}
    for k in range(opens + 1):
        open_fresh(page, url, pid)
        expect(page.get_by_test_id("scene-3d")).to_have_attribute("data-complete", "true", timeout=120_000)
        t = page.evaluate("""(native) => {
            const one = (name, type) => performance.getEntriesByName(name, type).at(-1);
            const start = one("wits:plan-open-start", "mark").startTime;
            const sharp = window.__texels.find((e) => Number(e.texel) <= Math.max(native, Number(e.pixel)));
            return [one("wits:plan-open", "measure").duration, sharp ? sharp.at - start : NaN,
                    one("wits:scene-first-frame", "mark").startTime - start]; }""", native)
        if k:  # the first open warms the server's caches
            for name, v in zip(times, t):
                times[name].append(v / 1e3)
    if shot:
        (HERE.parent / "test-artifacts").mkdir(exist_ok=True)
        page.screenshot(path=HERE.parent / "test-artifacts" / f"{shot}.png")
    context.close()
    return {name: statistics.median(v) for name, v in times.items()}


def ensure_user(c, name: str) -> None:
    r = c.post("/api/users", json={"username": name, "password": PASSWORD, "role": "planner"})
    assert r.status_code == 201 or "exists" in r.text, r.text


def warm_up(page, url, pid) -> None:
    """One unmeasured open, waited for longer than open_fresh does: a fresh server loads the
    terrain for its first simulation of the plan, and the first tiles open the COGs."""
    page.goto(f"{url}/#/plans/{pid}")
    page.reload()
    for view in ("overhead-view", "scene-3d"):
        expect(page.get_by_test_id(view)).to_have_attribute("data-ready", "true", timeout=300_000)


def opens(page, url, pid) -> tuple[list, list]:
    warm_up(page, url, pid)
    open_fresh(page, url, pid)  # warm-up: the browser's caches
    overhead, scene = [], []
    for _ in range(OPENS):
        open_fresh(page, url, pid)
        o, s, _ = open_times(page)
        overhead.append(o)
        scene.append(s)
    return overhead, scene


def settle(page) -> None:
    """Wait until the overhead view has loaded every tile of what it shows."""
    page.wait_for_function("""() => { const w = document.querySelector('[data-testid=overhead-view]');
        return w.dataset.tilesLoading === '0' && w.dataset.resolution; }""", timeout=60_000)
    page.wait_for_timeout(300)


def canvas_box(page) -> dict:
    return page.evaluate(f"""() => {{ const b = document.querySelector('{OVERHEAD} canvas').getBoundingClientRect();
        return {{x: b.left, y: b.top, width: b.width, height: b.height}}; }}""")


ZOOM_JS = """([fx, fy, extent, native, stepMs]) => new Promise((done, fail) => {
  // Wheel steps at the screen point of terrain fraction (fx, fy) on the fitted view: each step one
  // zoom level, or what is left to native, and sent once the previous one has ended (its moveend),
  // at least stepMs after it.
  const wrap = document.querySelector('[data-testid=overhead-view]');
  const canvas = wrap.querySelector('canvas');
  const box = canvas.getBoundingClientRect();
  const r0 = Number(wrap.dataset.resolution);
  const [x0, y0, x1, y1] = extent;
  const x = box.left + box.width / 2 + (fx - 0.5) * (x1 - x0) / r0;
  const y = box.top + box.height / 2 + (fy - 0.5) * (y1 - y0) / r0;
  const loaded0 = Number(wrap.dataset.tilesLoaded);
  const resolution = () => Number(wrap.dataset.resolution);
  const atNative = () => Math.abs(resolution() / native - 1) < 1e-3;
  let t0 = 0, tLast = 0, steps = 0, finished = false, waiting = false;
  const finish = (result, error) => { finished = true; observer.disconnect(); error ? fail(error) : done(result); };
  const step = () => {
    const level = Math.min(1, Math.log2(resolution() / native));
    tLast = performance.now();
    if (!steps) t0 = tLast;
    steps++;
    waiting = true;
    canvas.dispatchEvent(new WheelEvent('wheel', { bubbles: true, cancelable: true, deltaMode: 0,
      deltaY: -300 * level, clientX: x, clientY: y }));
  };
  const observer = new MutationObserver(() => {
    if (finished) return;
    if (waiting && resolution() !== before) {  // the step's moveend
      waiting = false;
      before = resolution();
      if (!atNative()) {
        if (steps >= 20) return finish(null, new Error(`not at native after 20 steps: ${resolution()}`));
        setTimeout(step, Math.max(0, stepMs - (performance.now() - tLast)));
        return;
      }
      ended = performance.now();
      complete = wrap.dataset.renderComplete;  // a render complete of the native view comes after
      return;
    }
    if (!waiting && atNative() && wrap.dataset.tilesLoading === '0' && complete !== wrap.dataset.renderComplete)
      finish({ seconds: (performance.now() - t0) / 1000, gesture: (ended - t0) / 1000, steps,
               tiles: Number(wrap.dataset.tilesLoaded) - loaded0, from: r0, to: resolution(),
               x: x - box.left, y: y - box.top });
  });
  let before = resolution(), ended = 0, complete = wrap.dataset.renderComplete;
  observer.observe(wrap, { attributeFilter: ['data-resolution', 'data-render-complete'] });
  step();
  setTimeout(() => { if (!finished) finish(null,
    new Error(`not at native resolution with all tiles after 120 s: ${JSON.stringify(wrap.dataset)}`)); }, 120000);
})"""


def zoom_to_native(page, extent, native, fx=0.5, fy=0.5) -> dict:
    return page.evaluate(ZOOM_JS, [fx, fy, extent, native, STEP_MS])


# A left-button drag dispatched in the page, one pointer move per display frame: x sweeps ±amp px
# at `speed` px/s (a triangle wave), y drifts by `drift` px/s. Frames are the changes of the
# overhead view's data-frames, timed in the page. With `keep` the promise is left on window.__pan
# and the call returns at once (several sessions at the same time).
PAN_JS = """([seconds, amp, speed, drift, fy, keep]) => {
  const wrap = document.querySelector('[data-testid=overhead-view]');
  const canvas = wrap.querySelector('canvas');
  const box = canvas.getBoundingClientRect();
  const cx = box.left + box.width / 2, cy = box.top + fy * box.height;
  const at = [];
  const loaded0 = Number(wrap.dataset.tilesLoaded);
  const promise = new Promise((done) => {
    const observer = new MutationObserver(() => at.push(performance.now()));
    observer.observe(wrap, { attributeFilter: ['data-frames'] });
    let x = cx, y = cy;
    const fire = (type) => canvas.dispatchEvent(new PointerEvent(type, { bubbles: true, cancelable: true,
      pointerId: 1, pointerType: 'mouse', isPrimary: true, button: 0, buttons: type === 'pointerup' ? 0 : 1,
      clientX: x, clientY: y }));
    fire('pointerdown');
    const t0 = performance.now();
    let moves = 0;
    const step = () => {
      const t = (performance.now() - t0) / 1000;
      if (t > seconds) {
        fire('pointerup');
        observer.disconnect();
        const gaps = at.slice(1).map((v, k) => v - at[k]).sort((a, b) => a - b);
        done({ fps: (at.length - 1) / (at[at.length - 1] - at[0]) * 1000, gap: gaps[gaps.length >> 1],
               p95: gaps[Math.floor(gaps.length * 0.95)], frames: at.length, moves,
               tiles: Number(wrap.dataset.tilesLoaded) - loaded0,
               size: `${Math.round(box.width)}x${Math.round(box.height)}` });
        return;
      }
      const phase = (t * speed / amp) % 4;  // triangle wave: 0 -> +amp -> 0 -> -amp -> 0
      x = cx + amp * (phase < 1 ? phase : phase < 3 ? 2 - phase : phase - 4);
      y = cy - drift * t;
      moves++;
      fire('pointermove');
      requestAnimationFrame(step);
    };
    requestAnimationFrame(step);
  });
  if (!keep) return promise;
  window.__pan = promise;
  return null;
}"""


def pan(page, seconds=PAN_S, amp=100, speed=300, drift=80, fy=0.75, keep=False):
    return page.evaluate(PAN_JS, [seconds, amp, speed, drift, fy, keep])


def orbit(page) -> list:
    """bench_web.py's orbit of the 3D view (without reopening the plan): fps, median gap, canvas, triangles."""
    return orbit_in_page(page, ORBIT_S)


def scene_stats(page) -> dict:
    return page.evaluate("""() => { const d = document.querySelector('[data-testid=scene-3d]').dataset;
        return {triangles: d.triangles, chunks: d.chunks, finest: d.finestZoomUnderRover,
                chunkZoom: d.chunkZoomUnderRover, complete: d.complete, frames: d.frames}; }""")


def seek_middle(page) -> None:
    slider = page.get_by_role("slider", name="Playback position")
    expect(slider).not_to_have_attribute("max", "0", timeout=60_000)
    slider.evaluate("""(s) => { s.value = String(Number(s.max) / 2);
        s.dispatchEvent(new Event('input', { bubbles: true })); }""")


def wait_scene_settled(page, timeout=60.0) -> dict:
    """Until every chunk the 3D view wants is drawn (data-complete, if the view has it) and it stops
    drawing new frames for 1 s."""
    deadline = time.monotonic() + timeout
    last, since = None, time.monotonic()
    while time.monotonic() < deadline:
        s = scene_stats(page)
        if s != last:
            last, since = s, time.monotonic()
        elif time.monotonic() - since > 1.0 and s["complete"] in (None, "true"):
            return s
        time.sleep(0.1)
    return last


def status_kb(pid: int) -> dict:
    out = {}
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            key, _, value = line.partition(":")
            if key in ("VmRSS", "RssAnon", "RssFile"):
                out[key] = int(value.split()[0])
    return out


class Sampler(threading.Thread):
    """Peak VmRSS / RssAnon of a process, sampled every 0.2 s until stopped."""

    def __init__(self, pid):
        super().__init__(daemon=True)
        self.pid, self.peak, self.samples, self.halt = pid, {"VmRSS": 0, "RssAnon": 0}, 0, threading.Event()

    def run(self):
        while not self.halt.wait(0.2):
            s = status_kb(self.pid)
            self.samples += 1
            for k in self.peak:
                self.peak[k] = max(self.peak[k], s.get(k, 0))


def mb(kb) -> str:
    return f"{kb / 1024:.0f} MB"


def new_session(browser, url):
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    page.goto(url)
    log_in(page, "bench")
    expect(page.get_by_role("link").first).to_be_visible()
    return context, page


def main() -> int:
    SCRATCH.mkdir(parents=True, exist_ok=True)
    print(f"mission-scale terrain in the browser (issue 11; headless Chromium, viewport "
          f"{VIEWPORT['width']}x{VIEWPORT['height']})")
    data_dir = prepared_data_dir()
    server = Server(data_dir)
    fresh = status_kb(server.proc.pid)
    try:
        with server.client() as c, sync_playwright() as p:
            ensure_user(c, "bench")
            pid, terrain = mission_plan(c)
            overview = overview_plan(c, terrain)
            base_pid = make_plan(c, "Baseline 200 m", 7, 200, 200, 10)[0]
            tiles = terrain["tiles"]
            cell = min(terrain["info"]["cell_size"]) if isinstance(terrain["info"]["cell_size"], list) \
                else terrain["info"]["cell_size"]
            native = cell / 2 ** (tiles["maxzoom"] - tiles["height_zoom"])
            shape = terrain["info"]["shape"]
            browser = launch(p)
            try:
                context, page = new_session(browser, server.url)
                gl = page.evaluate("""() => { const gl = document.createElement("canvas").getContext("webgl2");
                    const info = gl && gl.getExtension("WEBGL_debug_renderer_info");
                    return gl ? gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER) : "none"; }""")
                print(f"  terrain: DEM {shape[1]}x{shape[0]} at {cell:g} m, tiles z {tiles['minzoom']}-"
                      f"{tiles['maxzoom']} (height_zoom {tiles['height_zoom']}, native {native:g} m/px); "
                      f"WebGL: {gl}")

                # 1. plan open
                over, scene = opens(page, server.url, pid)
                after_open = status_kb(server.proc.pid)
                b_over, b_scene = opens(page, server.url, base_pid)
                print(f"  plan open (200 m route, 4 hazards), median of {OPENS} after a warm-up:")
                print(f"    -> overhead view drawn  {statistics.median(over):6.2f} s (max {max(over):.2f} s; "
                      f"target < 1 s); baseline 200 m synthetic terrain {statistics.median(b_over):.2f} s")
                print(f"    -> 3D first frame       {statistics.median(scene):6.2f} s (max {max(scene):.2f} s; "
                      f"target < 1 s); baseline 200 m synthetic terrain {statistics.median(b_scene):.2f} s")

                # 6. the first view at 1280 x 720
                small = first_view(browser, server.url, pid, native, "bench-mission-1280x720")
                b_small = first_view(browser, server.url, base_pid, 0.1, "bench-200m-1280x720")
                print("  first view at 1280x720, median of 3 opens (6):")
                print(f"    -> overhead view complete  {small['overhead']:6.2f} s (every tile of the route's frame); "
                      f"baseline 200 m synthetic plan {b_small['overhead']:.2f} s")
                print(f"    -> 3D texel at the target <= a screen pixel {small['sharp']:6.2f} s, every chunk in sight "
                      f"{small['complete']:.2f} s; baseline 200 m plan {b_small['sharp']:.2f} s, "
                      f"{b_small['complete']:.2f} s")

                # 3 (baseline first: the view is fitted after an open). 2. zoom. 3. pan at native.
                # On the plan without waypoints: it opens on the whole terrain.
                open_fresh(page, server.url, overview)
                settle(page)
                whole = pan(page)
                settle(page)
                open_fresh(page, server.url, overview)
                settle(page)
                z = zoom_to_native(page, terrain["info"]["bounds"], native)
                settle(page)
                size = canvas_box(page)
                native_pan = pan(page)
                print(f"  zoom whole terrain ({z['from']:.1f} m/px) -> native ({z['to']:.3f} m/px), {z['steps']} "
                      f"wheel steps (each once the last ended, >= {STEP_MS} ms apart) at the middle ({size['width']:.0f}x{size['height']:.0f} px "
                      f"map):")
                print(f"    first step -> render complete with every tile {z['seconds']:6.2f} s, {z['tiles']} tiles "
                      f"loaded (no target); baseline: the gesture itself {z['gesture']:.2f} s")
                print(f"  pan at native resolution, {PAN_S:.0f} s drag, one move per display frame "
                      f"({native_pan['moves']} moves):")
                print(f"    {native_pan['fps']:6.1f} fps, median {native_pan['gap']:.1f} ms / p95 {native_pan['p95']:.1f} "
                      f"ms between frames, {native_pan['tiles']} tiles loaded (target >= 40 fps)")
                print(f"    baseline, same drag at the whole-terrain zoom: {whole['fps']:.1f} fps, median "
                      f"{whole['gap']:.1f} ms between frames, {whole['tiles']} tiles loaded")

                # 5. 3D at a playback position
                open_fresh(page, server.url, pid)
                seek_middle(page)
                s = wait_scene_settled(page)
                fps, gap, size3d, tri_orbit = orbit(page)
                after = wait_scene_settled(page, 20)
                open_fresh(page, server.url, base_pid)
                seek_middle(page)
                base_s = wait_scene_settled(page)
                b_fps, b_gap, _, _ = orbit(page)
                finest = s.get("finest")
                dem_ok = finest not in (None, "") and int(finest) >= tiles["height_zoom"]
                print(f"  3D view, playback at the middle of the path ({size3d} px canvas):")
                print(f"    {s['triangles']} triangles drawn, {s['chunks']} chunks, finest zoom under the rover "
                      f"{finest} (height_zoom {tiles['height_zoom']} = the DEM's {cell:g} m cells: "
                      f"{'yes' if dem_ok else 'NO'}); all chunks drawn: {s['complete']}")
                print(f"    orbit {ORBIT_S:.0f} s: {fps:6.1f} fps, median {gap:.1f} ms between frames, up to "
                      f"{tri_orbit} triangles (target >= 30 fps); after it {after['triangles']} triangles, "
                      f"{after['chunks']} chunks, finest zoom under the rover {after['finest']}")
                print(f"    baseline, same orbit on the 200 m synthetic plan: {b_fps:.1f} fps, median {b_gap:.1f} ms "
                      f"({base_s['triangles']} triangles)")
                context.close()

                # 4. server RSS with 5 sessions panning at native resolution
                idle = status_kb(server.proc.pid)
                sampler = Sampler(server.proc.pid)
                sampler.start()
                sessions = []
                places = [(0.5, 0.5), (0.3, 0.2), (0.7, 0.8), (0.35, 0.75), (0.65, 0.25)]
                for fx, fy in places[:SESSIONS]:
                    ctx, pg = new_session(browser, server.url)
                    open_fresh(pg, server.url, overview)
                    zoom_to_native(pg, terrain["info"]["bounds"], native, fx, fy)
                    sessions.append((ctx, pg))
                t0 = time.monotonic()
                panning = Sampler(server.proc.pid)
                panning.start()
                for i, (_, pg) in enumerate(sessions):
                    pan(pg, SESSION_S, amp=200, speed=400, drift=60 * (1 if i % 2 else -1), fy=0.8,
                        keep=True)
                results = [pg.evaluate("window.__pan") for _, pg in sessions]
                wall = time.monotonic() - t0
                for sm in (sampler, panning):
                    sm.halt.set()
                    sm.join()
                end = status_kb(server.proc.pid)
                for ctx, _ in sessions:
                    ctx.close()
                tiles_total = sum(r["tiles"] for r in results)
                print(f"  server memory, {SESSIONS} sessions zoomed to native at different places, dragging "
                      f"{SESSION_S:.0f} s at once ({wall:.0f} s, {tiles_total} tiles loaded, "
                      f"{statistics.median(r['fps'] for r in results):.1f} fps median per session):")
                print(f"    peak while panning: VmRSS {mb(panning.peak['VmRSS'])}, RssAnon "
                      f"{mb(panning.peak['RssAnon'])} ({panning.samples} samples; target < 1 GB); including the "
                      f"sessions' opening and zoom: VmRSS {mb(sampler.peak['VmRSS'])}, RssAnon "
                      f"{mb(sampler.peak['RssAnon'])}; at the end VmRSS {mb(end['VmRSS'])}")
                print(f"    baseline, the server before the sessions (after the parts above): VmRSS "
                      f"{mb(idle['VmRSS'])}, RssAnon {mb(idle['RssAnon'])}; just started: VmRSS "
                      f"{mb(fresh['VmRSS'])}, RssAnon {mb(fresh['RssAnon'])}; after the mission plan's opens: "
                      f"VmRSS {mb(after_open['VmRSS'])}, RssAnon {mb(after_open['RssAnon'])}")
            finally:
                browser.close()
    finally:
        server.stop()
    print(f"  (load average at the end {' / '.join(f'{v:.1f}' for v in os.getloadavg())} on "
          f"{os.cpu_count()} cores: other work on the machine slows every figure)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
