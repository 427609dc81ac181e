"""The chunked 3D terrain on a terrain far larger than one mesh: a 2048 × 2048 DEM at 0.25 m in a Mars
CRS (projected coordinates of 10⁶ m, so the world shift matters), uploaded through the API. At every
playback position the chunk under the rover is drawn at height_zoom, with the DEM's own cells as
vertices, and the terrain stays within its triangle and chunk budget. With an ortho finer than the
DEM, the rover's ground drapes the ortho's own finest tiles."""
from pathlib import Path

import numpy as np
import pytest
import rasterio
from playwright.sync_api import expect
from rasterio.transform import Affine

from server import upload_ready
from ui import open_plan, screenshot, server_with_users

CELLS, CELL = 2048, 0.25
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
    for cx, cy, r in [(150, 350, 40), (300, 125, 25), (410, 440, 60)]:
        d = np.hypot(x - cx, y - cy) / r
        z -= np.where(d < 1, 2.5 * (1 - d ** 2), 0)
    with rasterio.open(path, "w", driver="GTiff", width=CELLS, height=CELLS, count=1, dtype="float32",
                       crs=MARS, transform=Affine(CELL, 0, WEST, 0, -CELL, NORTH), nodata=np.nan,
                       tiled=True, blockxsize=512, blockysize=512, compress="deflate", predictor=3) as f:
        f.write(z.astype(np.float32), 1)


@pytest.fixture(scope="module")
def server(request, tmp_path_factory):
    root = tmp_path_factory.mktemp("e2e-scene3d-lod")
    s = server_with_users(request, ana="scientist")
    dem(root / "big.tif")
    with s.client() as c:
        s.terrain = upload_ready(c, "Big DEM", {"dem": root / "big.tif"})
        # A drive through the middle of the terrain, about 250 m from its edges.
        plan_on(c, s.terrain, "Long way", [(WEST + 236, NORTH - 276), (WEST + 276, NORTH - 276), (WEST + 296, NORTH - 246)])
    return s


def plan_on(c, terrain: dict, name: str, points) -> None:
    plan = c.post("/api/plans", json={"name": name, "terrain_id": terrain["id"], "rover": "m2020"}).json()
    r = c.put(f"/api/plans/{plan['id']}/waypoints",
              json={"waypoints": [{"x": x, "y": y} for x, y in points], "revision": plan["revision"]})
    assert r.status_code == 200, r.text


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


def settle(page, zoom: int, after_frame: int = -1) -> dict[str, str]:
    """The view's stats once the rover's ground is at ``zoom`` and every chunk the view wants is drawn,
    in a frame drawn after ``after_frame``.

    The stats are read in the same evaluation as the condition: read apart, a playback move between
    the two could be seen half-done (the chunks of the new position still loading); and a frame after
    the move is required, or the previous position's settled state would answer at once.
    """
    handle = page.wait_for_function(
        f"""([zoom, after]) => {{ const d = {SCENE}.dataset;
            return Number(d.frames) > after && d.finestZoomUnderRover === zoom && d.complete === 'true'
                ? {{...d}} : false; }}""", arg=[str(zoom), after_frame], timeout=60_000)
    return handle.json_value()


def test_the_ground_under_the_rover_is_drawn_at_the_dems_cell_size(server, page):
    zoom = server.terrain["tiles"]["height_zoom"]
    assert zoom >= 3  # 2048 cells: 8 tiles a side at height_zoom, a real quadtree above them
    slider = page.get_by_role("slider", name="Playback position")
    expect(slider).not_to_have_attribute("max", "0", timeout=90_000)
    length = float(slider.get_attribute("max"))
    for s in (1.0, length / 2, length - 1):
        before = int(stats(page)["frames"])
        slider.fill(str(s))
        now = settle(page, zoom, before)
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
        page.mouse.wheel(0, 600)  # zoom out, away from the terrain: one notch per animation frame
        page.evaluate("() => new Promise(done => requestAnimationFrame(() => done()))")
    far = settle(page, zoom, int(near["frames"]))
    assert int(far["triangles"]) < int(near["triangles"]), (near, far)
    assert int(far["chunkZoomUnderRover"]) >= zoom + BELOW, far


ORTHO_CELLS, ORTHO_CELL = 1024, 0.5  # a 512 m DEM at 0.5 m under a 0.125 m ortho: maxzoom = height_zoom + 2


def test_with_an_ortho_the_rovers_ground_drapes_the_orthos_finest_tiles(tmp_path, server, browser):
    transform = Affine(ORTHO_CELL, 0, WEST, 0, -ORTHO_CELL, NORTH)
    y, x = np.mgrid[0:ORTHO_CELLS, 0:ORTHO_CELLS].astype(np.float32) * ORTHO_CELL
    with rasterio.open(tmp_path / "dem.tif", "w", driver="GTiff", width=ORTHO_CELLS, height=ORTHO_CELLS, count=1,
                       dtype="float32", crs=MARS, transform=transform) as f:
        f.write((2 * np.sin(x / 40) * np.cos(y / 60)).astype(np.float32), 1)
    n = ORTHO_CELLS * 4
    grey = ((np.add.outer(np.arange(n) // 8, np.arange(n) // 8) % 2) * 120 + 60).astype(np.uint8)  # 1 m checks
    with rasterio.open(tmp_path / "ortho.tif", "w", driver="GTiff", width=n, height=n, count=1, dtype="uint8", crs=MARS,
                       transform=Affine(ORTHO_CELL / 4, 0, WEST, 0, -ORTHO_CELL / 4, NORTH), tiled=True,
                       blockxsize=512, blockysize=512, compress="deflate") as f:
        f.write(grey, 1)
    s = server
    start = (WEST + 200, NORTH - 300)
    with s.client() as c:
        terrain = upload_ready(c, "DEM and ortho", {"dem": tmp_path / "dem.tif", "ortho": tmp_path / "ortho.tif"})
        plan_on(c, terrain, "Ortho drive", [start, (start[0] + 30, start[1])])
    tiles = terrain["tiles"]
    assert "ortho" in tiles["layers"] and tiles["maxzoom"] == tiles["height_zoom"] + 2, tiles
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    requested = []
    page.on("request", lambda r: requested.append(r.url))
    open_plan(page, s, "ana", "Ortho drive")
    expect(page.get_by_role("slider", name="Playback position")).not_to_have_attribute("max", "0", timeout=90_000)
    page.get_by_role("slider", name="Playback position").fill("1")
    settle(page, tiles["height_zoom"])
    # The ortho tile of maxzoom under the rover (1 m east of the start), 256 × 0.125 = 32 m a side.
    z, span = tiles["maxzoom"], 256 * ORTHO_CELL / 4
    tx, ty = int((start[0] + 1 - WEST) // span), int((NORTH - start[1]) // span)
    assert any(u.endswith(f"/ortho/{z}/{tx}/{ty}.jpg") or u.endswith(f"/ortho/{z}/{tx}/{ty}.png") for u in requested), \
        [u for u in requested if "/ortho/" in u][-10:]
    assert not [u for u in requested if "/hillshade/" in u]
    screenshot(page.get_by_test_id("scene-3d"), "scene-3d-lod-ortho")
    before = int(stats(page)["frames"])
    follow = page.get_by_role("button", name="Follow camera")  # on by default, joining the rover on Play:
    follow.click()  # off, and on again: close to the rover now (1 m checks, crisp, no seams)
    follow.click()
    settle(page, tiles["height_zoom"], before)
    screenshot(page.get_by_test_id("scene-3d"), "scene-3d-lod-ortho-near")
