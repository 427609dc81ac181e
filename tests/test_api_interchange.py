"""Import and export over a real server: every format, all-or-nothing imports, roles, and `wits plan`."""
import csv
import io
import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from cli_run import run_wits
from server import free_port, shared_server, user_on
from utm_dem import latitude_on_central_meridian, write_utm_dem

WITS = Path(sys.executable).with_name("wits")
HAZARD_FIELDS = ("x", "y", "z", "radius", "comment", "source")


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def server(request):
    return shared_server(request)



@pytest.fixture(scope="module")
def tokens(admin):
    out = {}
    for role in ("viewer", "scientist", "planner"):
        user_on(admin, f"{role}-x", role, "a long password")
        out[role] = admin.post(f"/api/users/{role}-x/tokens", json={"name": "t"}).json()["token"]
    return out


@pytest.fixture
def plan(admin):
    """A plan on a synthetic terrain with two hazards and a three-waypoint drive."""
    terrain = admin.post("/api/terrains/synthetic", json={"seed": 5, "size_m": 40, "cell_size": 0.1}).json()
    p = admin.post("/api/plans", json={"name": "export me", "terrain_id": terrain["id"], "rover": "msl",
                                       "settings": {"step": 0.1, "safe_distance": 1.5, "collision_distance": 0.4,
                                                    "mode": "small_angle"}}).json()
    admin.post(f"/api/plans/{p['id']}/hazards", json={"x": 20, "y": 21, "radius": 1.5, "comment": "rock, big"})
    admin.post(f"/api/plans/{p['id']}/hazards", json={"x": 9, "y": 30, "z": 1.0, "radius": 0.5, "source": "auto"})
    r = admin.put(f"/api/plans/{p['id']}/waypoints", headers={"If-Match": '"3"'},
                  json={"waypoints": [{"x": 5, "y": 5}, {"x": 20, "y": 18}, {"x": 35, "y": 30}]})
    assert r.status_code == 200, r.text
    return admin.get(f"/api/plans/{p['id']}").json()


def _hazards(client, plan_id):
    return [{k: h[k] for k in HAZARD_FIELDS} for h in client.get(f"/api/plans/{plan_id}/hazards").json()]


def _waypoints(client, plan_id):
    return client.get(f"/api/plans/{plan_id}/waypoints").json()["waypoints"]


def test_every_format_exports_with_its_type_and_file_name(admin, plan):
    pid = plan["id"]
    types = {"plan.json": "application/json", "hazards.geojson": "application/geo+json", "hazards.csv": "text/csv",
             "waypoints.geojson": "application/geo+json", "waypoints.csv": "text/csv", "poses.csv": "text/csv",
             "path.geojson": "application/geo+json"}
    files = {}
    for name, media in types.items():
        r = admin.get(f"/api/plans/{pid}/export/{name}")
        assert r.status_code == 200, (name, r.text)
        assert r.headers["content-type"].split(";")[0] == media
        assert r.headers["content-disposition"] == f'attachment; filename="plan-{pid}-{name}"'
        files[name] = r.content
    hazards, waypoints = _hazards(admin, pid), _waypoints(admin, pid)
    assert [{k: float(v) if k in ("x", "y", "radius") else v for k, v in h.items()} for h in hazards] == \
        json.loads(files["plan.json"])["hazards"]
    rows = list(csv.DictReader(io.StringIO(files["hazards.csv"].decode())))
    assert [(float(r["x"]), float(r["y"]), float(r["z"]), float(r["radius"]), r["comment"], r["source"])
            for r in rows] == [tuple(h[k] for k in HAZARD_FIELDS) for h in hazards]
    features = json.loads(files["hazards.geojson"])["features"]
    assert [f["geometry"]["coordinates"] + [f["properties"]["radius"]] for f in features] == \
        [[h["x"], h["y"], h["radius"]] for h in hazards]
    assert list(csv.DictReader(io.StringIO(files["waypoints.csv"].decode()))) == \
        [{"x": repr(float(w["x"])), "y": repr(float(w["y"]))} for w in waypoints]
    assert [f["geometry"]["coordinates"] for f in json.loads(files["waypoints.geojson"])["features"]] == \
        [[w["x"], w["y"]] for w in waypoints]

    simulation = admin.get(f"/api/plans/{pid}/simulation").json()
    table = list(csv.reader(io.StringIO(files["poses.csv"].decode())))
    columns = dict(zip(table[0], zip(*table[1:])))
    for name, values in simulation["samples"].items():
        if name == "wheel_z":
            got = np.column_stack([[float(v) if v else np.nan for v in columns[f"wheel_z_{w}"]] for w in
                                   ("left_front", "left_middle", "left_rear", "right_front", "right_middle",
                                    "right_rear")])
            np.testing.assert_array_equal(got, np.array(values, dtype=float))
        elif name == "hazard_class":
            assert list(columns[name]) == values
        else:
            np.testing.assert_array_equal([float(v) if v else np.nan for v in columns[name]],
                                          np.array(values, dtype=float), err_msg=name)
    spans = json.loads(files["path.geojson"])["features"]
    assert [(f["properties"]["start_s"], f["properties"]["end_s"], f["properties"]["class"]) for f in spans] == \
        [(s["start_s"], s["end_s"], s["class"]) for s in simulation["segments"]]
    assert spans[0]["geometry"]["coordinates"][0] == [5.0, 5.0] and spans[-1]["geometry"]["coordinates"][-1] == \
        [35.0, 30.0]
    r = admin.get(f"/api/plans/{pid}/export/path.kml")  # a synthetic terrain has no CRS
    assert r.status_code == 422
    assert r.json()["error"]["message"] == "the terrain has no CRS: KML needs geographic coordinates"
    assert admin.get(f"/api/plans/{pid}/export/plan.xml").status_code == 422
    assert admin.get(f"/api/plans/{pid}/export.geojson").status_code == 200  # the whole-plan GeoJSON stays


def test_a_plan_file_imports_as_an_equal_new_plan(admin, plan):
    doc = admin.get(f"/api/plans/{plan['id']}/export/plan.json").content
    r = admin.post("/api/plans/import", content=doc, headers={"Content-Type": "application/json"})
    assert r.status_code == 201, r.text
    new = r.json()
    assert new["id"] != plan["id"] and new["revision"] == 1
    assert {k: new[k] for k in ("name", "terrain_id", "rover", "settings")} == \
        {k: plan[k] for k in ("name", "terrain_id", "rover", "settings")}
    assert _hazards(admin, new["id"]) == _hazards(admin, plan["id"])
    assert _waypoints(admin, new["id"]) == _waypoints(admin, plan["id"])
    assert admin.get(f"/api/plans/{new['id']}/simulation").json()["segments"] == \
        admin.get(f"/api/plans/{plan['id']}/simulation").json()["segments"]


def test_a_bad_plan_file_creates_nothing_and_lists_its_rows(admin, plan):
    doc = json.loads(admin.get(f"/api/plans/{plan['id']}/export/plan.json").content)
    doc["hazards"][1]["radius"] = 0
    doc["waypoints"][0]["x"] = -50
    text = json.dumps(doc, indent=2)
    before = len(admin.get("/api/plans").json())
    r = admin.post("/api/plans/import", content=text, headers={"Content-Type": "application/json"})
    assert r.status_code == 422 and r.json()["error"]["code"] == "bad_rows"
    rows = r.json()["error"]["rows"]
    lines = text.splitlines()
    assert [row["field"] for row in rows] == ["hazards[1].radius", "waypoints[0].x"]
    assert rows[0]["line"] == next(i + 1 for i, s in enumerate(lines) if '"radius": 0' in s)
    doc["hazards"][1]["radius"], doc["waypoints"][0]["x"] = 1.0, 5.0
    doc["terrain"]["id"] = 999_999
    r = admin.post("/api/plans/import", content=json.dumps(doc), headers={"Content-Type": "application/json"})
    assert r.status_code == 422 and r.json()["error"]["rows"][0]["field"] == "terrain.id"
    r = admin.post("/api/plans/import", content=b"{not json", headers={"Content-Type": "application/json"})
    assert r.status_code == 422 and r.json()["error"]["rows"][0]["line"] == 1
    assert len(admin.get("/api/plans").json()) == before


def test_a_hazard_file_imports_all_or_nothing_in_one_revision(admin, plan):
    pid, rev = plan["id"], plan["revision"]
    before = _hazards(admin, pid)
    bad = b"x,y,radius,comment\n10,10,1,ok\n11,11,-1,negative\n12,12,1,ok\n"
    r = admin.post(f"/api/plans/{pid}/hazards/import", files={"file": ("h.csv", bad, "text/csv")},
                   headers={"If-Match": f'"{rev}"'})
    assert r.status_code == 422
    error = r.json()["error"]
    assert error["code"] == "bad_rows" and error["field"] == "file"
    assert error["rows"] == [{"line": 3, "message": "radius must be > 0, got -1.0", "field": "radius"}]
    assert _hazards(admin, pid) == before and admin.get(f"/api/plans/{pid}").json()["revision"] == rev

    good = b"x,y,z,radius,comment\n10,10,,1,first\n12,12,0.5,2,second\n"
    r = admin.post(f"/api/plans/{pid}/hazards/import", files={"file": ("h.csv", good, "text/csv")},
                   data={"revision": str(rev)})
    assert r.status_code == 200, r.text
    added = _hazards(admin, pid)[len(before):]
    stored = admin.get(f"/api/plans/{pid}/hazards").json()[len(before):]
    assert r.json() == {"revision": rev + 1, "plan_id": pid, "count": 2, "hazards": stored, "waypoints": []}
    assert [(h["x"], h["y"], h["radius"], h["comment"]) for h in added] == [(10, 10, 1, "first"), (12, 12, 2, "second")]
    assert added[0]["z"] is not None and added[1]["z"] == 0.5  # no z: the terrain height there

    geojson = admin.get(f"/api/plans/{pid}/export/hazards.geojson").content
    r = admin.post(f"/api/plans/{pid}/hazards/import", files={"file": ("h.geojson", geojson)},
                   headers={"If-Match": f'"{rev + 1}"'})
    assert r.status_code == 200 and r.json()["count"] == len(before) + 2
    assert _hazards(admin, pid)[len(before) + 2:] == _hazards(admin, pid)[:len(before) + 2]

    stale = admin.post(f"/api/plans/{pid}/hazards/import", files={"file": ("h.csv", good)},
                       headers={"If-Match": f'"{rev}"'})
    assert stale.status_code == 409
    # Adding, like adding one hazard, needs no basis (docs/design.md §8.1); a plan revision given is checked.
    unnamed = admin.post(f"/api/plans/{pid}/hazards/import", files={"file": ("h.csv", good)})
    assert unnamed.status_code == 200 and unnamed.json()["revision"] == rev + 3, unnamed.text
    assert {h["version"] for h in unnamed.json()["hazards"]} == {rev + 3}
    empty = admin.post(f"/api/plans/{pid}/hazards/import", files={"file": ("h.csv", b"x,y,radius\n")},
                       headers={"If-Match": f'"{rev + 3}"'})
    assert empty.status_code == 422 and empty.json()["error"]["field"] == "file"
    assert admin.get(f"/api/plans/{pid}").json()["revision"] == rev + 3


def test_a_waypoint_file_replaces_the_waypoints(admin, plan):
    pid, rev = plan["id"], plan["revision"]
    r = admin.put(f"/api/plans/{pid}/waypoints/import", files={"file": ("w.csv", b"x,y\n1,2\n3,4\n50,4\n")},
                  headers={"If-Match": f'"{rev}"'})
    assert r.status_code == 422 and r.json()["error"]["rows"][0]["line"] == 4
    assert len(_waypoints(admin, pid)) == 3
    line = {"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, "geometry": {
        "type": "LineString", "coordinates": [[1, 2], [3, 4], [30, 35]]}}]}
    r = admin.put(f"/api/plans/{pid}/waypoints/import", headers={"If-Match": f'"{rev}"'},
                  files={"file": ("route", json.dumps(line).encode(), "application/geo+json")})
    route = [{"x": 1, "y": 2}, {"x": 3, "y": 4}, {"x": 30, "y": 35}]
    assert r.status_code == 200 and r.json() == {"revision": rev + 1, "plan_id": pid, "count": 3, "hazards": [],
                                                 "waypoints": route}
    assert _waypoints(admin, pid) == route


def test_roles_viewers_export_scientists_import_points_planners_import_plans(server, plan, tokens):
    pid = plan["id"]
    csv_file = {"file": ("h.csv", b"x,y,radius\n10,10,1\n")}
    doc = server.client().get(f"/api/plans/{pid}/export/plan.json").content
    with server.client(tokens["viewer"]) as viewer:
        assert viewer.get(f"/api/plans/{pid}/export/hazards.csv").status_code == 200
        assert viewer.post(f"/api/plans/{pid}/hazards/import", files=csv_file,
                           headers={"If-Match": f'"{plan["revision"]}"'}).status_code == 403
        assert viewer.put(f"/api/plans/{pid}/waypoints/import", files=csv_file).status_code == 403
        assert viewer.post("/api/plans/import", content=doc).status_code == 403
    with server.client(tokens["scientist"]) as scientist:
        r = scientist.post(f"/api/plans/{pid}/hazards/import", files=csv_file,
                           headers={"If-Match": f'"{plan["revision"]}"'})
        assert r.status_code == 200 and r.json()["count"] == 1
        assert scientist.post("/api/plans/import", content=doc).status_code == 403
    with server.client(tokens["planner"]) as planner:
        assert planner.post("/api/plans/import", content=doc).status_code == 201
    with server.client(token=None) as anonymous:
        assert anonymous.get(f"/api/plans/{pid}/export/plan.json").status_code == 401


def test_the_path_kml_of_a_terrain_with_a_crs_is_in_longitude_and_latitude(admin, tmp_path):
    dem = write_utm_dem(tmp_path / "utm.tif")
    with open(dem, "rb") as f:
        terrain = admin.post("/api/terrains", data={"name": "UTM 11N"}, files={"dem": ("utm.tif", f)}).json()
    p = admin.post("/api/plans", json={"name": "north", "terrain_id": terrain["id"]}).json()
    admin.put(f"/api/plans/{p['id']}/waypoints", headers={"If-Match": '"1"'},
              json={"waypoints": [{"x": 500_000, "y": 10}, {"x": 500_000, "y": 30}]})
    r = admin.get(f"/api/plans/{p['id']}/export/path.kml")
    assert r.status_code == 200 and r.headers["content-type"] == "application/vnd.google-earth.kml+xml"
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    marks = ET.fromstring(r.content).findall(".//k:Placemark", ns)
    assert len(marks) == 1
    lonlat = np.array([p.split(",") for p in marks[0].findtext(".//k:coordinates", namespaces=ns).split()], float)
    np.testing.assert_allclose(lonlat[:, 0], -117.0, atol=1e-9)
    np.testing.assert_allclose(lonlat[[0, -1], 1], latitude_on_central_meridian([10, 30]), atol=2e-9)
    fc = admin.get(f"/api/plans/{p['id']}/export/waypoints.geojson").json()
    assert "UTM zone 11N" in fc["crs"]["properties"]["name"]
    r = admin.put(f"/api/plans/{p['id']}/waypoints/import", headers={"If-Match": '"2"'},
                  files={"file": ("w.geojson", json.dumps(fc).encode())})
    assert r.status_code == 200 and r.json()["count"] == 2


def _wits(*args, process: bool = False, **env):
    """``wits plan ARGS``: the first call of the test as a real process, the others in this one (cli_run)."""
    if not process:
        return run_wits("plan", *args, **env)
    return subprocess.run([str(WITS), "plan", *args], capture_output=True, text=True, timeout=120,
                          env={**os.environ, **env})


def test_wits_plan_export_and_import_against_the_server(server, plan, tokens, tmp_path):
    out = tmp_path / "plan.json"
    run = _wits("export", str(plan["id"]), "--format", "plan.json", "-o", str(out), "--url", server.url,
                "--token", server.token, process=True)
    assert run.returncode == 0, run.stderr
    assert json.loads(out.read_text())["name"] == "export me"
    run = _wits("import", str(out), WITS_URL=server.url, WITS_TOKEN=server.token)  # from the environment
    assert run.returncode == 0, run.stderr
    new_id = int(run.stdout.strip())
    with server.client() as admin:
        assert _hazards(admin, new_id) == _hazards(admin, plan["id"])
    run = _wits("export", str(plan["id"]), "--format", "waypoints.csv", "--url", server.url, "--token", server.token)
    assert run.returncode == 0 and run.stdout.splitlines()[0] == "x,y"

    doc = json.loads(out.read_text())
    doc["hazards"][0]["radius"] = -1
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc, indent=2))
    run = _wits("import", str(bad), "--url", server.url, "--token", server.token)
    line = next(i + 1 for i, s in enumerate(bad.read_text().splitlines()) if '"radius": -1' in s)
    assert run.returncode == 3 and f"line {line} (hazards[0].radius): radius must be > 0" in run.stderr
    run = _wits("import", str(out), "--url", server.url, "--token", tokens["viewer"])
    assert run.returncode == 3 and "planner role" in run.stderr
    run = _wits("import", str(tmp_path / "missing.json"), "--url", server.url, "--token", server.token)
    assert run.returncode == 3 and "cannot read" in run.stderr
    run = _wits("export", "999999", "--url", server.url, "--token", server.token)
    assert run.returncode == 3 and "no plan 999999" in run.stderr
    run = _wits("export", str(plan["id"]), "--url", f"http://127.0.0.1:{free_port()}", "--token", "x")
    assert run.returncode == 4 and "cannot reach" in run.stderr


FORMULAS = ['=HYPERLINK("http://evil.example/?d="&A2,"open")', "+1+1", "-2 m step", "@SUM(A1:A9)", "\t=1+1",
            "\r=1+1", "'=already quoted", "''@twice", "'plain quote", "rock = boulder"]


def test_csv_exports_are_inert_in_spreadsheets_and_import_back_unchanged(admin, plan):
    """OWASP's CSV injection advice: a cell a spreadsheet would run as a formula starts with a quote; wits'
    own import takes it off again, so the round trip keeps every comment."""
    pid = plan["id"]
    for i, comment in enumerate(FORMULAS):
        r = admin.post(f"/api/plans/{pid}/hazards", json={"x": 2 + i, "y": 3, "radius": 0.5, "comment": comment})
        assert r.status_code == 201, r.text
    exported = admin.get(f"/api/plans/{pid}/export/hazards.csv").content
    cells = [row["comment"] for row in csv.DictReader(io.StringIO(exported.decode(), newline=""))][-len(FORMULAS):]
    for cell, original in zip(cells, FORMULAS):
        # What a spreadsheet sees: nothing begins with a formula trigger.
        assert cell[0] not in "=+-@\t\r", cell
    assert cells[:8] == ["'" + c for c in FORMULAS[:8]] and cells[8:] == FORMULAS[8:]

    other = admin.post("/api/plans", json={"name": "round trip", "terrain_id": plan["terrain_id"]}).json()
    r = admin.post(f"/api/plans/{other['id']}/hazards/import", files={"file": ("h.csv", exported, "text/csv")},
                   headers={"If-Match": f'"{other["revision"]}"'})
    assert r.status_code == 200, r.text
    assert [h["comment"] for h in _hazards(admin, other["id"])][-len(FORMULAS):] == FORMULAS
