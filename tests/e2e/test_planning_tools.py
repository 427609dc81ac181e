"""The planning tools in a real browser: suggested hazards, route repair, import and export."""
import csv
import io
import re
from pathlib import Path

import pytest
from playwright.sync_api import expect


import ui
from ui import screenshot, server_with_users


@pytest.fixture(scope="module")
def server(request, tmp_path_factory):
    s = server_with_users(request, pat="planner")
    return s


def open_fresh(browser, server, name, waypoints, hazards=()):
    return ui.open_fresh(browser, server, "pat", name, waypoints, hazards, viewport=(1400, 1000))


def api(server, path):
    with server.client() as c:
        r = c.get(path)
        assert r.status_code == 200, r.text
        return r.json()


def test_suggested_hazards_are_accepted_as_auto_or_rejected(browser, server):
    page, plan = open_fresh(browser, server, "Detect drive", [(20, 20), (80, 20)])
    panel = page.get_by_role("region", name="Suggested hazards")
    panel.get_by_role("button", name="Detect hazards").click()
    expect(panel.get_by_role("status")).to_contain_text(re.compile(r"^\d+ suggested"), timeout=30_000)  # a cold server may compile detection first
    items = panel.get_by_role("list", name="Suggestions").get_by_role("listitem")
    n = items.count()
    assert n > 0  # the synthetic terrain has rocks and crater rims
    screenshot(page.get_by_test_id("overhead-view"), "overhead-suggestions")
    first = items.first.inner_text()
    comment = re.match(r"(.+?) at \(", first).group(1)
    panel.get_by_role("button", name=re.compile(r"^Accept suggestion 1:")).click()
    expect(items).to_have_count(n - 1)
    hazards = api(server, f"/api/plans/{plan['id']}/hazards")
    assert len(hazards) == 1 and hazards[0]["source"] == "auto" and hazards[0]["comment"] == comment
    panel.get_by_role("button", name=re.compile(r"^Reject suggestion 1:")).click()
    expect(items).to_have_count(n - 2)
    assert len(api(server, f"/api/plans/{plan['id']}/hazards")) == 1  # rejecting stores nothing
    panel.get_by_label("Slope (°)").fill("-3")
    panel.get_by_role("button", name="Detect hazards").click()
    expect(panel.get_by_role("alert").filter(has_text="a positive number")).to_be_visible()


def test_route_repair_proposes_a_ghost_path_and_accepting_makes_the_drive_safe(browser, server):
    page, plan = open_fresh(browser, server, "Repair drive", [(20, 50), (80, 50)], [(50, 50, 4.0, "boulder field")])
    check = page.get_by_role("region", name="Path check")
    expect(check.get_by_role("button", name=re.compile(r"^collision"))).to_have_count(1)
    panel = page.get_by_role("region", name="Route repair")
    panel.get_by_role("button", name="Propose a safe route").click()
    expect(panel.get_by_role("status")).to_contain_text("Proposed:", timeout=30_000)
    assert len(api(server, f"/api/plans/{plan['id']}/waypoints")["waypoints"]) == 2  # nothing changed yet
    screenshot(page.get_by_test_id("overhead-view"), "overhead-ghost-path")
    panel.get_by_role("button", name="Accept route").click()
    expect(check.get_by_role("button", name=re.compile(r"^collision"))).to_have_count(0)
    waypoints = api(server, f"/api/plans/{plan['id']}/waypoints")["waypoints"]
    assert len(waypoints) >= 3 and waypoints[0] == {"x": 20, "y": 50} and waypoints[-1] == {"x": 80, "y": 50}
    summary = api(server, f"/api/plans/{plan['id']}/simulation")["summary"]
    assert summary["risky_m"] == 0 and summary["collision_m"] == 0 and summary["violations"] == 0
    page.get_by_role("button", name="Undo").click()
    expect(check.get_by_role("button", name=re.compile(r"^collision"))).to_have_count(1)


def test_exports_download_and_a_bad_import_lists_its_rows_and_imports_nothing(browser, server, tmp_path):
    page, plan = open_fresh(browser, server, "Files drive", [(20, 20), (80, 20)], [(50, 25, 2.0, "dune")])
    panel = page.get_by_role("region", name="Import and export")
    with page.expect_download() as info:
        panel.get_by_role("link", name="Hazards (CSV)").click()
    rows = list(csv.DictReader(io.StringIO(Path(info.value.path()).read_text())))
    assert len(rows) == 1 and float(rows[0]["x"]) == 50 and float(rows[0]["radius"]) == 2 and rows[0]["comment"] == "dune"
    with page.expect_download() as info:
        panel.get_by_role("link", name="Path with classes (GeoJSON)").click()
    assert '"FeatureCollection"' in Path(info.value.path()).read_text()

    bad = tmp_path / "bad.csv"
    bad.write_text("x,y,radius,comment\n30,30,1,ok\n31,31,-1,negative\n32,abc,1,not a number\n")
    panel.get_by_label("Import hazards (CSV or GeoJSON)").set_input_files(bad)
    listed = panel.get_by_role("list", name="Bad rows").get_by_role("listitem")
    expect(listed).to_have_count(2)
    expect(listed.nth(0)).to_contain_text("line 3")
    expect(listed.nth(1)).to_contain_text("line 4")
    assert len(api(server, f"/api/plans/{plan['id']}/hazards")) == 1  # nothing of the bad file

    good = tmp_path / "good.csv"
    good.write_text("x,y,radius,comment\n30,30,1,first\n60,15,1.5,second\n")
    panel.get_by_label("Import hazards (CSV or GeoJSON)").set_input_files(good)
    expect(panel.get_by_role("status")).to_have_text("2 hazards imported from good.csv.")
    assert len(api(server, f"/api/plans/{plan['id']}/hazards")) == 3
    page.get_by_role("button", name="Undo").click()
    expect(page.get_by_role("button", name="Redo")).to_be_enabled()
    assert [h["comment"] for h in api(server, f"/api/plans/{plan['id']}/hazards")] == ["dune"]


def test_an_exported_plan_imports_as_a_new_plan_and_a_bad_one_lists_its_entries(browser, server, tmp_path):
    import json

    page, plan = open_fresh(browser, server, "Round trip drive", [(20, 20), (60, 40)], [(40, 30, 1.5, "crater")])
    with page.expect_download() as info:
        page.get_by_role("region", name="Import and export").get_by_role("link", name="Plan (JSON)").click()
    exported = json.loads(Path(info.value.path()).read_text())
    exported["name"] = "Round trip copy"
    good = tmp_path / "copy.json"
    good.write_text(json.dumps(exported, indent=2))
    page.get_by_role("link", name="All plans").click()
    importer = page.get_by_role("region", name="Import a plan")
    importer.get_by_label("Plan file (JSON)").set_input_files(good)
    expect(importer.get_by_role("status")).to_have_text("Imported “Round trip copy”.")
    page.get_by_role("link", name="Round trip copy").click()
    expect(page.get_by_label("Waypoint 2 X (m)")).to_have_value("60.00")
    copy = next(p for p in api(server, "/api/plans") if p["name"] == "Round trip copy")
    assert [(h["x"], h["y"], h["radius"], h["comment"]) for h in api(server, f"/api/plans/{copy['id']}/hazards")] \
        == [(40, 30, 1.5, "crater")]

    page.get_by_role("link", name="All plans").click()
    exported["hazards"][0]["radius"] = -1
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(exported, indent=2))
    before = len(api(server, "/api/plans"))
    importer = page.get_by_role("region", name="Import a plan")
    importer.get_by_label("Plan file (JSON)").set_input_files(bad)
    expect(importer.get_by_role("list", name="Bad entries").get_by_role("listitem")).to_have_count(1)
    expect(importer.get_by_role("listitem")).to_contain_text(re.compile(r"line \d+ \(hazards\[0\]\.radius\)"))
    assert len(api(server, "/api/plans")) == before


def test_detection_on_a_big_terrain_runs_as_a_job_with_progress_and_cancel(browser, server):
    """A 200 m terrain at 5 cm (16 M cells): detection takes seconds, so the panel shows the job's
    progress bar and Cancel; a cancelled detection keeps nothing. (The detection's work goes with the
    cells; a terrain's generation with its area: 1.4 s here at 200 m, 5 s at 400 m of 10 cm.)"""
    with server.client() as c:
        terrain = c.post("/api/terrains/synthetic", json={"name": "Big detect terrain", "seed": 8, "size_m": 200,
                                                          "cell_size": 0.05}).json()
        plan = c.post("/api/plans", json={"name": "Big detect drive", "terrain_id": terrain["id"]}).json()
        c.put(f"/api/plans/{plan['id']}/waypoints", json={"waypoints": [{"x": 25, "y": 25}, {"x": 175, "y": 150}]},
              headers={"If-Match": f'"v{plan["waypoints_version"]}"'}).raise_for_status()
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    ui.open_plan(page, server, "pat", "Big detect drive")
    panel = page.get_by_role("region", name="Suggested hazards")
    panel.get_by_role("button", name="Detect hazards").click()
    bar = panel.get_by_role("progressbar", name="Detection progress")
    expect(bar).to_be_visible()
    panel.get_by_role("button", name="Cancel").click()
    expect(panel.get_by_role("status")).to_have_text("Detection cancelled.", timeout=60_000)
    expect(bar).to_be_hidden()
    expect(panel.get_by_role("list", name="Suggestions").get_by_role("listitem")).to_have_count(0)
    with server.client() as c:
        jobs = [j for j in c.get("/api/jobs").json() if j["plan_id"] == plan["id"]]
    assert [j["state"] for j in jobs] == ["cancelled"] and jobs[0]["result"] is None
