"""Opening the app in the browser as a given user."""
from pathlib import Path

from playwright.sync_api import expect

from server import Server, shared_server, upload_ready, user_on

PASSWORD = "a long browser password"


class ModuleServer:
    """The worker's shared server as one browser module sees it: attributes a module sets (a terrain it
    uploaded) stay its own, everything else is the shared :class:`server.Server`'s."""

    def __init__(self, server: Server):
        self.__dict__["_server"] = server

    def __getattr__(self, name):
        return getattr(self._server, name)


def server_with_users(request, **roles) -> ModuleServer:
    """The worker's shared server (server.shared_server; one for every module of a worker, API and browser)
    with a user per ``name=role``, all with :data:`PASSWORD` (made by the first module that asks).

    Like every module on a shared server, a browser module makes its own plans with names no other module
    uses and never edits "First drive" (docs/testing.md, "Shared servers")."""
    s = shared_server(request)
    with s.client() as admin:
        for name, role in roles.items():
            user_on(admin, name, role, PASSWORD)  # or made by an earlier module, with this role
    return ModuleServer(s)


def log_in(page, user, password=PASSWORD):
    page.get_by_label("User name").fill(user)
    page.get_by_label("Password").fill(password)
    page.get_by_role("button", name="Log in").click()


def plan_link(server, plan_name) -> str:
    """The app's address of the plan named ``plan_name`` (``#/plans/<id>``, as a colleague shares it)."""
    with server.client() as admin:
        ids = [p["id"] for p in admin.get("/api/plans").json() if p["name"] == plan_name]
    assert len(ids) == 1, f"{len(ids)} plans are named {plan_name!r}"
    return f"{server.url}/#/plans/{ids[0]}"


def open_plan(page, server, user, plan_name):
    """Log in on the plan's own address and land on the plan. Not through the plan list: a page of its
    own costs Chromium about a second of CPU, and the list is tested where it is the point
    (test_login_and_plans, test_accessibility, test_upload)."""
    page.goto(plan_link(server, plan_name))
    log_in(page, user)
    expect(page.get_by_test_id("overhead-view")).to_be_visible()


ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts"


def make_plan(server: Server, name: str, waypoints, hazards=(), rover="m2020") -> dict:
    """A plan on the default synthetic terrain with ``waypoints`` [(x, y)] and ``hazards`` [(x, y, r, comment)]."""
    with server.client() as c:
        terrain_id = c.get("/api/plans").json()[0]["terrain_id"]
        plan = c.post("/api/plans", json={"name": name, "terrain_id": terrain_id, "rover": rover}).json()
        revision = plan["revision"]
        for x, y, radius, comment in hazards:
            r = c.post(f"/api/plans/{plan['id']}/hazards",
                       json={"x": x, "y": y, "radius": radius, "comment": comment, "revision": revision})
            assert r.status_code == 201, r.text
            revision = r.json()["revision"]
        r = c.put(f"/api/plans/{plan['id']}/waypoints",
                  json={"waypoints": [{"x": x, "y": y} for x, y in waypoints], "revision": revision})
        assert r.status_code == 200, r.text
        return c.get(f"/api/plans/{plan['id']}").json()


def screenshot(locator, name: str) -> Path:
    """Save a screenshot of ``locator`` under test-artifacts/ (kept by CI, looked at by people)."""
    ARTIFACTS.mkdir(exist_ok=True)
    path = ARTIFACTS / f"{name}.png"
    locator.screenshot(path=path)
    return path


def open_fresh(browser, server, user, name, waypoints, hazards=(), viewport=(1300, 900)):
    """A new plan made through the API, opened in a new page once its path check has a result."""
    import re

    plan = make_plan(server, name, waypoints, hazards)
    page = browser.new_page(viewport={"width": viewport[0], "height": viewport[1]}, accept_downloads=True)
    open_plan(page, server, user, name)
    # A fresh server may still be compiling the solver for its first simulation.
    expect(page.get_by_role("region", name="Path check")).to_contain_text(re.compile(r"\d+\.\d m: safe"), timeout=90_000)
    return page, plan


def eventually(read, done, timeout=30.0):
    """``read()`` once ``done(value)`` holds, polled every 0.1 s, or its last value after ``timeout``
    (for the caller's assertion to fail on). For what the server has stored after a change in the
    page: the page may show the change before its write has been answered."""
    import time

    deadline = time.monotonic() + timeout
    while True:
        value = read()
        if done(value) or time.monotonic() > deadline:
            return value
        time.sleep(0.1)


def scene_still(page, frames: int = 10, timeout: float = 30_000) -> None:
    """Until the 3D view has drawn no new frame for ``frames`` animation frames in a row (it draws on
    demand: a frame for each change, e.g. a tile, the rover moved, the layout resized), within ``timeout``
    ms. For reading its pixels once it is still, instead of waiting a fixed time after it is ready."""
    view_still(page, "scene-3d", frames, timeout)


def view_still(page, test_id: str, frames: int = 10, timeout: float = 30_000) -> None:
    """Until the view ``test_id`` (the 3D view, the overhead view: each counts its frames in
    ``data-frames``) has drawn no new frame for ``frames`` animation frames in a row, within ``timeout`` ms."""
    page.wait_for_function("""([id, quiet]) => {
      const view = document.querySelector(`[data-testid=${id}]`);
      const all = window.__witsStill || (window.__witsStill = {});
      const seen = all[id] || (all[id] = {frames: null, still: 0});
      if (view.dataset.frames === seen.frames) seen.still++; else { seen.frames = view.dataset.frames; seen.still = 0; }
      if (seen.still < quiet) return false;
      delete all[id];
      return true;
    }""", arg=[test_id, frames], polling="raf", timeout=timeout)


def box_still(locator, frames: int = 10, timeout: float = 30_000) -> dict:
    """``locator``'s bounding box once it has stayed the same for ``frames`` animation frames in a row
    (e.g. a panel that moves out of the rover's way after it opened), within ``timeout`` ms."""
    locator.evaluate("""(element, [quiet, timeout]) => new Promise((done, fail) => {
      const start = performance.now();
      let last = '', still = 0;
      const look = () => {
        const r = element.getBoundingClientRect(), now = [r.x, r.y, r.width, r.height].join();
        if (now === last) still++; else { last = now; still = 0; }
        if (still >= quiet) done();
        else if (performance.now() - start > timeout) fail(new Error(`still moving after ${timeout} ms`));
        else requestAnimationFrame(look);
      };
      requestAnimationFrame(look);
    })""", [frames, timeout])
    return locator.bounding_box()


# Elements sticking out of their parent, which clips or scrolls them (a scroll container's content
# may be wider than the container: that is what it scrolls). Map and chart internals are left out:
# OpenLayers and uPlot size their own layers to their viewport.
OVERFLOWING = """() => {
  const out = [];
  const skip = (e) => e.closest('.ol-viewport, .uplot, canvas, svg');
  for (const e of document.querySelectorAll('body *')) {
    const parent = e.parentElement;
    if (!parent || skip(e) || e.getClientRects().length === 0) continue;
    const style = getComputedStyle(parent);
    if (/(auto|scroll)/.test(style.overflowX)) continue;
    const a = e.getBoundingClientRect(), b = parent.getBoundingClientRect();
    if (a.width > 0 && (a.right > b.right + 1 || a.left < b.left - 1)) {
      out.push(`${e.tagName.toLowerCase()}${e.getAttribute('aria-label') ? '[' + e.getAttribute('aria-label') + ']' : ''}` +
               `.${e.className} in ${parent.tagName.toLowerCase()}.${parent.className}: ` +
               `${Math.round(a.left)}..${Math.round(a.right)} outside ${Math.round(b.left)}..${Math.round(b.right)}`);
    }
  }
  return {overflowing: out.slice(0, 10), scrollWidth: document.documentElement.scrollWidth, width: innerWidth};
}"""


def assert_fits(page, where):
    """No element wider than its container and no horizontal scrollbar (docs/webapp.md "Layout")."""
    found = page.evaluate(OVERFLOWING)
    assert found["scrollWidth"] <= found["width"], f"{where}: a horizontal scrollbar ({found})"
    assert found["overflowing"] == [], f"{where}: {found['overflowing']}"


def scene_image(page):
    """The 3D view's canvas as an (rows, cols, 4) array of RGBA values (the renderer keeps its drawing
    buffer for this)."""
    return canvas_image(page, "scene-3d")


def canvas_image(page, test_id: str):
    """The canvas of the view ``test_id`` (WebGL or 2D: OpenLayers composes every layer of the overhead
    view into one) as an (rows, cols, 4) array of RGBA values. The bytes come over as one base64 string:
    as a JSON array of numbers (millions at 2560 x 1440) each read took seconds."""
    import base64

    import numpy as np

    width, height, data = page.evaluate("""(id) => {
      const shown = document.querySelector(`[data-testid=${id}] canvas`);
      const c = document.createElement('canvas'); c.width = shown.width; c.height = shown.height;
      const ctx = c.getContext('2d'); ctx.drawImage(shown, 0, 0);
      const bytes = ctx.getImageData(0, 0, c.width, c.height).data;
      let text = '';
      for (let i = 0; i < bytes.length; i += 0x8000) text += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
      return [c.width, c.height, btoa(text)];
    }""", test_id)
    return np.frombuffer(base64.b64decode(data), dtype=np.uint8).astype(np.int16).reshape(height, width, 4)


def upload_utm_terrain(server: Server, folder: Path, name: str, dem, ortho, cell: float, corner) -> dict:
    """Upload a DEM (float32 rows of ``cell`` m) and its finer single-band ortho (uint8, as many pixels
    per cell as it is larger) as GeoTIFFs in UTM 11N with their north-west corner at ``corner`` (x, y),
    and wait until the terrain is prepared."""
    import rasterio
    from rasterio.transform import Affine

    x0, y1 = corner
    fine = cell * dem.shape[1] / ortho.shape[1]
    stem = name.lower().replace(" ", "_")
    files = {"dem": folder / f"{stem}_dem.tif", "ortho": folder / f"{stem}_ortho.tif"}
    with rasterio.open(files["dem"], "w", driver="GTiff", width=dem.shape[1], height=dem.shape[0], count=1,
                       dtype="float32", crs="EPSG:32611", transform=Affine(cell, 0, x0, 0, -cell, y1),
                       nodata=-9999) as out:
        out.write(dem.astype("float32"), 1)
    with rasterio.open(files["ortho"], "w", driver="GTiff", width=ortho.shape[1], height=ortho.shape[0], count=1,
                       dtype="uint8", crs="EPSG:32611", transform=Affine(fine, 0, x0, 0, -fine, y1),
                       compress="deflate", tiled=True) as out:
        out.write(ortho, 1)
    with server.client() as c:
        return upload_ready(c, name, files, timeout=240)
