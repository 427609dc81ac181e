"""The chunked 3D terrain on a terrain far larger than one mesh: a 4096 × 4096 DEM at 0.25 m in a Mars
CRS (projected coordinates of 10⁶ m, so the world shift matters), uploaded through the API. At every
playback position the chunk under the rover is drawn at height_zoom, with the DEM's own cells as
vertices, and the terrain stays within its triangle and chunk budget."""
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import rasterio
from playwright.sync_api import expect
from rasterio.transform import Affine

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from ui import open_plan, screenshot, server_with_users  # noqa: E402

CELLS, CELL = 4096, 0.25
WEST, NORTH = 1_234_000.0, -250_000.0  # a Mars equirectangular CRS far from its origin
MARS = "+proj=eqc +lat_ts=0 +lon_0=0 +x_0=0 +y_0=0 +R=3396190 +units=m +no_defs"
# frontend/src/views/scene3d/chunks.ts: at most 200 chunks of 16² quads (640 triangles with skirts)
# beside the rover's forced ones; the rover, path and hazards add a few thousand.
QUADS, MAX_CHUNKS, TRIANGLES = 16, 200, 200 * 640 + 20_000
BELOW = 4  # log2(256 / QUADS): the chunk zoom whose vertices are DEM cells, below height_zoom
SCENE = "document.querySelector('[data-testid=scene-3d]')"


def dem(path: Path) -> None:
    """Rolling ground with a few craters; smooth enough for the rover to drive anywhere."""
    y, x = np.mgrid[0:CELLS, 0:CELLS].astype(np.float32) * CELL
    z = 3 * np.sin(x / 90) * np.cos(y / 130) + 0.4 * np.sin(x / 7 + y / 11)
    for cx, cy, r in [(300, 700, 40), (600, 250, 25), (820, 880, 60)]:
        d = np.hypot(x - cx, y - cy) / r
        z -= np.where(d < 1, 2.5 * (1 - d ** 2), 0)
    with rasterio.open(path, "w", driver="GTiff", width=CELLS, height=CELLS, count=1, dtype="float32",
                       crs=MARS, transform=Affine(CELL, 0, WEST, 0, -CELL, NORTH), nodata=np.nan,
                       tiled=True, blockxsize=512, blockysize=512, compress="deflate", predictor=3) as f:
        f.write(z.astype(np.float32), 1)


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    root = tmp_path_factory.mktemp("e2e-scene3d-lod")
    s = server_with_users(root, ana="scientist")
    path = root / "big.tif"
    dem(path)
    with s.client() as c, open(path, "rb") as f:
        r = c.post("/api/terrains", data={"name": "Big DEM"}, files={"dem": ("big.tif", f, "image/tiff")}, timeout=300)
        assert r.status_code == 201, r.text
        terrain = r.json()
        deadline = time.monotonic() + 300
        while terrain["status"] == "preparing" and time.monotonic() < deadline:
            time.sleep(1)
            terrain = c.get(f"/api/terrains/{terrain['id']}").json()
        assert terrain["status"] == "ready", terrain
        plan = c.post("/api/plans", json={"name": "Long way", "terrain_id": terrain["id"], "rover": "m2020"}).json()
        # A drive through the middle of the terrain, 500 m from its edges.
        points = [(WEST + 480, NORTH - 520), (WEST + 520, NORTH - 520), (WEST + 540, NORTH - 490)]
        r = c.put(f"/api/plans/{plan['id']}/waypoints",
                  json={"waypoints": [{"x": x, "y": y} for x, y in points], "revision": plan["revision"]})
        assert r.status_code == 200, r.text
    s.terrain = terrain
    yield s
    s.stop()


@pytest.fixture
def page(server, browser):
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    open_plan(page, server, "ana", "Long way")
    expect(page.get_by_test_id("scene-3d")).to_have_attribute("data-ready", "true", timeout=90_000)
    yield page
    assert not errors, errors


def stats(page) -> dict[str, str]:
    return page.evaluate(f"() => ({{...{SCENE}.dataset}})")


def settle(page, zoom: int) -> dict[str, str]:
    """Wait until the rover's ground is at ``zoom`` and every chunk the view wants has been drawn."""
    page.wait_for_function(f"() => {SCENE}.dataset.finestZoomUnderRover === '{zoom}' && {SCENE}.dataset.complete === 'true'",
                           timeout=60_000)
    return stats(page)


def test_the_ground_under_the_rover_is_drawn_at_the_dems_cell_size(server, page):
    zoom = server.terrain["tiles"]["height_zoom"]
    assert zoom >= 4  # 4096 cells: 16 tiles a side at height_zoom, a real quadtree above them
    slider = page.get_by_role("slider", name="Playback position")
    expect(slider).not_to_have_attribute("max", "0", timeout=90_000)
    length = float(slider.get_attribute("max"))
    for s in (1.0, length / 2, length - 1):
        slider.fill(str(s))
        now = settle(page, zoom)
        assert now["finestZoomUnderRover"] == str(zoom), (s, now)
        # DEM cells as vertices there (the chunk spans 16 of them), not just a tile of that zoom.
        assert int(now["chunkZoomUnderRover"]) >= zoom + BELOW, now
        assert 0 < int(now["chunks"]) <= MAX_CHUNKS + 20, now  # the rover's forced chunks may exceed the budget
        assert 0 < int(now["triangles"]) <= TRIANGLES, now
    screenshot(page.get_by_test_id("scene-3d"), "scene-3d-lod")


def test_zoomed_out_the_terrain_is_coarser_and_the_rover_keeps_its_finest_ground(server, page):
    """The selection is by screen-space error: from far away fewer, coarser chunks, but the rover's
    footprint stays at the DEM's cell size."""
    zoom = server.terrain["tiles"]["height_zoom"]
    expect(page.get_by_role("slider", name="Playback position")).not_to_have_attribute("max", "0", timeout=90_000)
    near = settle(page, zoom)
    canvas = page.get_by_role("img", name="3D view of the terrain, path and rover")
    canvas.hover()
    for _ in range(12):
        page.mouse.wheel(0, 600)  # zoom out, away from the terrain
        page.wait_for_timeout(50)
    page.wait_for_function(f"() => Number({SCENE}.dataset.frames) > {int(near['frames'])}")
    far = settle(page, zoom)
    assert int(far["triangles"]) < int(near["triangles"]), (near, far)
    assert int(far["chunkZoomUnderRover"]) >= zoom + BELOW, far
