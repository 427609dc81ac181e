"""Relief shading in the 3D view (issue 15): a DEM draped with an ortho is shaded by its slopes.

A north-south ridge under a uniform grey ortho: drawn unlit, both faces are the ortho's grey; lit by
the north-west sun of the overhead hillshade, the west face is brighter than flat ground and the east
face darker. Real GeoTIFFs uploaded through the API, the real browser drawing them."""
import numpy as np
import pytest
from playwright.sync_api import expect

from server import upload_ready
from ui import PASSWORD, assert_fits, make_plan, open_plan, scene_image, server_with_users

GREY, N, CELL, GRADE = 128, 240, 0.25, 0.4  # 60 m square; faces of atan(0.4) = 21.8 degrees
WEST, NORTH = 500000.0, 4000060.0


@pytest.fixture(scope="module")
def server(request):
    return server_with_users(request, dana="planner")


def write(path, data, dtype):
    import rasterio
    from rasterio.transform import Affine

    with rasterio.open(path, "w", driver="GTiff", width=data.shape[1], height=data.shape[0], count=1,
                       dtype=dtype, crs="EPSG:32611", transform=Affine(CELL * N / data.shape[1], 0, WEST, 0,
                                                                       -CELL * N / data.shape[0], NORTH)) as out:
        out.write(data.astype(dtype), 1)
    return path


def ridge_files(tmp_path):
    east = (np.arange(N) + 0.5) * CELL
    z = np.repeat((GRADE * (30 - np.abs(east - 30)))[None, :], N, axis=0)  # highest along x = 30 m
    return {"dem": write(tmp_path / "ridge.tif", z, "float32"),
            "ortho": write(tmp_path / "grey.tif", np.full((2 * N, 2 * N), GREY), "uint8")}


def ridge_plan(server, tmp_path):
    with server.client() as c:
        terrain = upload_ready(c, "Relief ridge", ridge_files(tmp_path))
        assert "ortho" in terrain["tiles"]["layers"], terrain["tiles"]
        plan = c.post("/api/plans", json={"name": "Relief ridge", "terrain_id": terrain["id"]}).json()
    return plan


def assert_shaded(page):
    """West face brighter than the ortho's grey, east face darker (the camera looks north)."""
    west, east = brightness(page, 0.25, 0.4, 0.45, 0.65), brightness(page, 0.6, 0.75, 0.45, 0.65)
    # Expected from Lambert's cosine under a sun at azimuth 315, altitude 35 (docs/webapp.md):
    # 1.16 x grey on the west face, 0.77 x on the east face.
    assert west > GREY * 1.08 and east < GREY * 0.85, (west, east)


def brightness(page, x0, x1, y0, y1):
    """Median grey of the 3D canvas over a box given in fractions of its width and height."""
    image = scene_image(page)
    rows, cols = image.shape[:2]
    box = image[round(y0 * rows):round(y1 * rows), round(x0 * cols):round(x1 * cols), :3]
    return float(np.median(box.mean(axis=2)))


@pytest.fixture(scope="module")
def ridge(server, tmp_path_factory):
    return ridge_plan(server, tmp_path_factory.mktemp("ridge"))


def test_an_ortho_is_shaded_by_the_slopes_under_it(server, browser, ridge):
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    plan = ridge
    open_plan(page, server, "dana", plan["name"])
    scene = page.get_by_test_id("scene-3d")
    expect(scene).to_have_attribute("data-ready", "true", timeout=60_000)
    expect(scene).to_have_attribute("data-relief", "vertex")
    assert_shaded(page)

    # Turned off, the ortho is shown as it is: its own grey on both faces.
    shade = page.get_by_role("button", name="Shade relief")
    expect(shade).to_have_attribute("aria-pressed", "true")
    frames = int(scene.get_attribute("data-frames"))
    shade.click()
    expect(shade).to_have_attribute("aria-pressed", "false")
    expect(scene).to_have_attribute("data-relief", "image")
    page.wait_for_function(f"() => Number(document.querySelector('[data-testid=scene-3d]').dataset.frames) > {frames}")
    for face in (brightness(page, 0.25, 0.4, 0.45, 0.65), brightness(page, 0.6, 0.75, 0.45, 0.65)):
        assert abs(face - GREY) <= 3, face
    shade.click()
    expect(scene).to_have_attribute("data-relief", "vertex")
    page.close()


@pytest.mark.parametrize("width, height", [(1280, 720), (2560, 1440)], ids=["1280x720", "2560x1440"])
def test_the_3d_views_buttons_fit_beside_an_ortho(server, browser, ridge, width, height):
    page = browser.new_page(viewport={"width": width, "height": height})
    open_plan(page, server, "dana", ridge["name"])
    expect(page.get_by_test_id("scene-3d")).to_have_attribute("data-ready", "true", timeout=60_000)
    expect(page.get_by_role("button", name="Shade relief")).to_be_visible()
    assert_fits(page, f"the plan page on an ortho at {width}x{height}")
    page.close()


def test_a_hillshade_is_not_shaded_twice(server, browser):
    make_plan(server, "Relief synthetic", [(20, 20), (40, 40)])
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    open_plan(page, server, "dana", "Relief synthetic")
    scene = page.get_by_test_id("scene-3d")
    expect(scene).to_have_attribute("data-ready", "true", timeout=60_000)
    expect(scene).to_have_attribute("data-relief", "image")
    expect(page.get_by_role("button", name="Shade relief")).to_be_hidden()
    page.close()


def test_before_its_tiles_exist_the_terrain_is_shaded_too(browser, tmp_path):
    """A terrain still being prepared is drawn from its height pyramid with the single overhead
    image (docs/webapp.md "3D terrain"): a server that runs no jobs keeps it there."""
    from server import Server

    (tmp_path / "data").mkdir()
    server = Server(tmp_path / "data", WITS_JOB_RUNNER="0", WITS_DEMO_PLAN="0")
    try:
        with server.client() as c:
            c.post("/api/users", json={"username": "dana", "password": PASSWORD, "role": "planner"}).raise_for_status()
            handles = {k: (p.name, p.read_bytes(), "image/tiff") for k, p in ridge_files(tmp_path).items()}
            terrain = c.post("/api/terrains", data={"name": "Relief preparing"}, files=handles).json()
            assert terrain["status"] == "preparing", terrain
            c.post("/api/plans", json={"name": "Relief preparing", "terrain_id": terrain["id"]}).raise_for_status()
        page = browser.new_page(viewport={"width": 1400, "height": 900})
        open_plan(page, server, "dana", "Relief preparing")
        scene = page.get_by_test_id("scene-3d")
        expect(scene).to_have_attribute("data-ready", "true", timeout=60_000)
        expect(scene).to_have_attribute("data-relief", "vertex")
        assert scene.get_attribute("data-chunks") is None  # not the chunked terrain
        assert_shaded(page)
        page.close()
    finally:
        server.stop()
