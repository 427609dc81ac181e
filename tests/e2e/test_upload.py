"""Uploading a DEM from the new-plan form: progress while it sends, the plan on it, errors at their field."""
import re
from pathlib import Path

import numpy as np
import pytest
from playwright.sync_api import expect

from ui import log_in, server_with_users

# Records every change of the bar's `value` and `hidden` attributes with its old value, so the
# whole sequence of states can be rebuilt afterwards: a loopback upload is over long before a
# test could poll the bar, and MutationObserver callbacks run after the change that queued them.
WATCH_PROGRESS = """() => {
  const bar = document.querySelector('progress[aria-label="Upload progress"]');
  window.__progressRecords = [];
  new MutationObserver((records) => {
    for (const r of records) window.__progressRecords.push([r.attributeName, r.oldValue]);
  }).observe(bar, {attributes: true, attributeFilter: ["value", "hidden"], attributeOldValue: true});
}"""

# The bar's states in order, as [value, max, visible]: each attribute's value after a change is the
# old value of its next change, or its current value after the last one.
PROGRESS_STATES = """() => {
  const bar = document.querySelector('progress[aria-label="Upload progress"]');
  const records = window.__progressRecords;
  const after = (i) => {
    const name = records[i][0];
    for (let j = i + 1; j < records.length; j++) if (records[j][0] === name) return records[j][1];
    return bar.getAttribute(name);
  };
  const first = (name) => { const r = records.find((r) => r[0] === name); return r ? r[1] : bar.getAttribute(name); };
  let value = first("value"), hidden = first("hidden");
  const states = [];
  records.forEach((r, i) => {
    if (r[0] === "value") value = after(i); else hidden = after(i);
    states.push([Number(value), Number(bar.getAttribute("max")), hidden === null]);
  });
  return states;
}"""


@pytest.fixture(scope="module")
def server(request, tmp_path_factory):
    if not (Path(__file__).resolve().parents[2] / "frontend" / "dist" / "index.html").exists():
        pytest.fail("the frontend is not built: `make test` builds it first")
    s = server_with_users(request, pat="planner")
    return s


@pytest.fixture
def page(server, browser):
    page = browser.new_page(viewport={"width": 1200, "height": 800})
    page.goto(server.url)
    log_in(page, "pat")
    expect(page.get_by_role("list", name="Plans")).to_contain_text("First drive")
    yield page


@pytest.fixture
def dem(tmp_path):
    """A real GeoTIFF DEM: 200 x 200 float32 cells of 1 m, UTM 11N, a gentle bowl with ripples."""
    import rasterio
    from rasterio.transform import Affine

    y, x = np.mgrid[0:200, 0:200].astype(np.float32)
    z = (0.0005 * ((x - 100) ** 2 + (y - 100) ** 2) + 0.3 * np.sin(x / 7) * np.cos(y / 11)).astype(np.float32)
    path = tmp_path / "crater_dem.tif"
    with rasterio.open(path, "w", driver="GTiff", width=200, height=200, count=1, dtype="float32",
                       crs="EPSG:32611", transform=Affine(1, 0, 500000, 0, -1, 4000200), nodata=-9999) as out:
        out.write(z, 1)
    return path


def choose_upload(page, plan_name):
    page.get_by_label("Plan name").fill(plan_name)
    page.get_by_role("group", name="Terrain").get_by_label("Upload a DEM").check()
    expect(page.get_by_label("Terrain seed")).to_be_hidden()
    expect(page.get_by_label("DEM file")).to_be_visible()


def counts(server):
    with server.client() as admin:
        return len(admin.get("/api/terrains").json()), len(admin.get("/api/plans").json())


def test_a_planner_uploads_a_dem_sees_the_progress_and_opens_the_plan_on_it(page, server, dem):
    choose_upload(page, "Crater rim")
    page.get_by_label("DEM file").set_input_files(dem)
    page.evaluate(WATCH_PROGRESS)
    page.get_by_role("button", name="Create plan").click()

    item = page.get_by_role("list", name="Plans").get_by_role("listitem").filter(has_text="Crater rim")
    expect(item).to_contain_text("on crater_dem.tif")
    states = page.evaluate(PROGRESS_STATES)
    shown = [(value, top) for value, top, visible in states if visible]
    assert shown, f"the progress bar was never shown: {states}"
    assert shown[-1][0] == shown[-1][1] == 1, f"the bar did not reach its end while shown: {states}"
    assert [v for v, _ in shown] == sorted(v for v, _ in shown), f"the bar went backwards: {states}"
    expect(page.locator('progress[aria-label="Upload progress"]')).to_be_hidden()  # only during the upload

    with server.client() as admin:
        terrain = [t for t in admin.get("/api/terrains").json() if t["name"] == "crater_dem.tif"]
    assert len(terrain) == 1 and terrain[0]["kind"] == "upload"
    assert terrain[0]["info"]["shape"] == [200, 200]

    item.get_by_role("link", name="Crater rim").click()
    expect(page.get_by_test_id("overhead-view")).to_be_visible()


@pytest.mark.parametrize("filename, says", [("notes.txt", "unsupported file type"), ("notes.tif", "notes.tif")])
def test_a_text_file_as_the_dem_is_explained_next_to_the_dem_field_and_nothing_is_created(
        page, server, tmp_path, filename, says):
    text = tmp_path / filename
    text.write_text("this is a field note, not a height map\n")
    before = counts(server)
    choose_upload(page, "Not a terrain")
    page.get_by_label("DEM file").set_input_files(text)
    page.get_by_role("button", name="Create plan").click()

    expect(page.get_by_label("DEM file")).to_have_accessible_description(
        re.compile(says, re.I))
    expect(page.get_by_label("Orthoimage (optional)")).to_have_accessible_description("")
    expect(page.get_by_label("Plan name")).to_have_accessible_description("")
    expect(page.get_by_role("button", name="Create plan")).to_be_enabled()
    assert counts(server) == before
    expect(page.get_by_role("list", name="Plans")).not_to_contain_text("Not a terrain")


def test_a_bad_ortho_is_explained_next_to_the_ortho_field(page, server, tmp_path, dem):
    ortho = tmp_path / "ortho.txt"
    ortho.write_text("no pixels here\n")
    before = counts(server)
    choose_upload(page, "Bad ortho")
    page.get_by_label("DEM file").set_input_files(dem)
    page.get_by_label("Orthoimage (optional)").set_input_files(ortho)
    page.get_by_role("button", name="Create plan").click()

    expect(page.get_by_label("Orthoimage (optional)")).to_have_accessible_description(
        re.compile("unsupported file type"))
    expect(page.get_by_label("DEM file")).to_have_accessible_description("")
    assert counts(server) == before


@pytest.fixture
def big_dem(tmp_path):
    """A 4000 x 4000 DEM (16 M cells; deflated, so a small upload) whose preparation takes seconds (in 9
    steps: a cancel lands mid-way; 6000 x 6000 took twice the CPU to show the same)."""
    import rasterio
    from rasterio.transform import Affine

    y = np.linspace(0, 40, 4000, dtype=np.float32)
    z = (np.sin(y)[:, None] * np.cos(y)[None, :] * 5).astype(np.float32)
    path = tmp_path / "wide_dem.tif"
    with rasterio.open(path, "w", driver="GTiff", width=4000, height=4000, count=1, dtype="float32",
                       crs="EPSG:32611", transform=Affine(1, 0, 400000, 0, -1, 4004000), tiled=True,
                       compress="deflate", predictor=3) as out:
        out.write(z, 1)
    return path


def test_a_terrain_preparation_shows_its_progress_can_be_cancelled_and_prepared_again(page, big_dem):
    choose_upload(page, "Wide plain")
    page.get_by_label("DEM file").set_input_files(big_dem)
    page.get_by_role("button", name="Create plan").click()

    item = page.get_by_role("list", name="Plans").get_by_role("listitem").filter(has_text="Wide plain")
    expect(item.get_by_role("progressbar", name="Preparation of wide_dem.tif")).to_be_visible(timeout=30_000)
    item.get_by_role("button", name="Cancel preparation of wide_dem.tif").click()
    expect(item.get_by_role("status")).to_contain_text("preparation failed: the preparation was cancelled",
                                                       timeout=30_000)
    expect(item.get_by_role("progressbar")).to_have_count(0)

    item.get_by_role("button", name="Prepare wide_dem.tif again").click()
    expect(item.get_by_role("progressbar", name="Preparation of wide_dem.tif")).to_be_visible()
    expect(item.get_by_role("status")).to_have_count(0, timeout=120_000)  # ready: no state shown
    item.get_by_role("link", name="Wide plain").click()
    expect(page.get_by_test_id("overhead-view")).to_be_visible()
