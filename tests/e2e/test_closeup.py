"""The rover close-up (issue 15): on a plane rising to the north, the rover heading north is drawn nose
up from its side, by the plane's angle; on a plane steeper than its tilt limit, the exceeded angles
are red. Real DEMs uploaded through the API, the real browser drawing them."""
import math
import re

import numpy as np
import pytest
from playwright.sync_api import expect

from server import upload_ready
from ui import open_plan, server_with_users


@pytest.fixture(scope="module")
def server(request):
    return server_with_users(request, cleo="planner")


def plane(tmp_path, name, grade):
    """A 60 m square GeoTIFF at 0.25 m rising ``grade`` (rise over run) to the north."""
    import rasterio
    from rasterio.transform import Affine

    n = 240
    north = np.arange(n)[::-1, None] * 0.25  # row 0 is the north edge
    z = np.repeat(grade * north, n, axis=1).astype(np.float32)
    path = tmp_path / name
    with rasterio.open(path, "w", driver="GTiff", width=n, height=n, count=1, dtype="float32", crs="EPSG:32611",
                       transform=Affine(0.25, 0, 500000, 0, -0.25, 4000060)) as out:
        out.write(z, 1)
    return path


def plan_on(server, tmp_path, name, grade):
    with server.client() as c:
        terrain = upload_ready(c, name, {"dem": plane(tmp_path, f"{name}.tif", grade)})
        plan = c.post("/api/plans", json={"name": name, "terrain_id": terrain["id"]}).json()
        c.put(f"/api/plans/{plan['id']}/waypoints", headers={"If-Match": f'"v{plan["waypoints_version"]}"'},
              json={"waypoints": [{"x": 500030, "y": 4000015}, {"x": 500030, "y": 4000045}]}).raise_for_status()
    return plan


def body_slope_deg(page):
    """The side view's body, as drawn: the angle of its bottom edge (SVG y is down, so z = -y)."""
    points = page.get_by_role("img", name="The rover from its left side").locator("[data-part=body]").get_attribute("points")
    (x0, y0), (x1, y1) = [tuple(map(float, p.split(","))) for p in points.split()[:2]]
    return math.degrees(math.atan2(-(y1 - y0), x1 - x0))


def test_the_close_up_shows_the_rover_tilted_by_the_ground(server, browser, tmp_path):
    plan = plan_on(server, tmp_path, "Closeup plane", 0.2)  # atan(0.2) = 11.3 degrees, heading north: nose up
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    open_plan(page, server, "cleo", plan["name"])
    closeup = page.get_by_role("region", name="Rover close-up")
    expect(closeup).to_be_visible(timeout=60_000)
    page.get_by_role("slider", name="Playback position").fill("10")
    expect(closeup).to_contain_text(re.compile(r"pitch 11\.3°"))
    assert abs(body_slope_deg(page) - math.degrees(math.atan(0.2))) < 0.1
    expect(closeup.locator(".over-limit")).to_have_count(0)
    shot = page.get_by_test_id("rover-closeup").screenshot()
    assert len(shot) > 2000  # something is drawn (the body, links and wheels over the ground)

    # Folded away to its button, for the part of the scene it covers; unfolded, drawn at the new pose.
    side = page.get_by_role("img", name="The rover from its left side")
    page.get_by_role("button", name="Hide close-up").click()
    expect(side).to_be_hidden()
    unfold = page.get_by_role("button", name="Show close-up")
    expect(unfold).to_have_attribute("aria-expanded", "false")
    page.get_by_role("slider", name="Playback position").fill("20")
    unfold.click()
    expect(side).to_be_visible()
    expect(closeup).to_contain_text(re.compile(r"pitch 11\.3°"))
    expect(page.get_by_role("button", name="Hide close-up")).to_have_attribute("aria-expanded", "true")
    page.close()


def test_an_exceeded_limit_is_red(server, browser, tmp_path):
    plan = plan_on(server, tmp_path, "Closeup steep", 0.8)  # 38.7 degrees: past m2020's 30 degree tilt limit
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    open_plan(page, server, "cleo", plan["name"])
    closeup = page.get_by_role("region", name="Rover close-up")
    expect(closeup).to_be_visible(timeout=60_000)
    page.get_by_role("slider", name="Playback position").fill("10")
    red = closeup.locator(".over-limit")
    expect(red.first).to_contain_text("pitch")
    assert red.first.evaluate("e => getComputedStyle(e).color") == "rgb(255, 107, 90)"
    page.close()
