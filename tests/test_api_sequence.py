"""GET /api/plans/{id}/sequence over a real server on loopback (SQLite: the route reads, it writes nothing),
and the same through wits.Client and `wits plan sequence`."""
import json
import math
from pathlib import Path

import jsonschema
import pytest
import yaml

import wits
from cli_run import run_wits
from server import shared_server
from wits.commands import CommandSequence

SCHEMA = json.loads((Path(__file__).parents[1] / "shared-schemas" / "CommandSequence.schema.json").read_text())
ROUTE = [{"x": 5, "y": 5}, {"x": 5, "y": 25}, {"x": 25, "y": 25}]   # north 20 m, then east 20 m


@pytest.fixture(scope="module")
def server(request):
    return shared_server(request, "sqlite")


@pytest.fixture(scope="module")
def plan(admin):
    terrain = admin.post("/api/terrains/synthetic", json={"seed": 5, "size_m": 30, "cell_size": 0.1}).json()
    r = admin.post("/api/plans", json={"name": "sequence drive", "terrain_id": terrain["id"], "rover": "m2020",
                                       "settings": {"step": 0.25, "start_heading_deg": 270}})
    assert r.status_code == 201, r.text
    created = r.json()
    r = admin.put(f"/api/plans/{created['id']}/waypoints", json={"waypoints": ROUTE},
                  headers={"If-Match": f'"{created["revision"]}"'})
    assert r.status_code == 200, r.text
    return {**created, "revision": r.json()["revision"]}


def test_the_sequence_is_the_route_as_commands_at_the_current_revision(admin, plan):
    r = admin.get(f"/api/plans/{plan['id']}/sequence")
    assert r.status_code == 200 and r.headers["content-type"] == "application/json"
    doc = r.json()
    jsonschema.validate(doc, SCHEMA, cls=jsonschema.Draft202012Validator)
    assert (doc["plan_id"], doc["revision"], doc["rover"]) == (plan["id"], plan["revision"], "m2020")
    speed, rate = 0.042, wits.rovers.get("m2020").turn_rate_deg_s
    got = [(c["kind"], c.get("angle_deg"), c.get("distance_m")) for c in doc["commands"]]
    # Facing west at the start: a quarter turn clockwise to north, 20 m, a quarter turn clockwise to east, 20 m.
    assert got == [("turn", 90.0, None), ("drive", None, 20.0), ("turn", 90.0, None), ("drive", None, 20.0)]
    assert doc["commands"][0]["start"]["heading_deg"] == 270.0 and doc["start_heading_deg"] == 270.0
    assert doc["totals"]["duration_s"] == pytest.approx(40 / speed + 180 / rate)
    assert doc["totals"]["distance_m"] == pytest.approx(40.0) and doc["totals"]["turn_deg"] == 180.0


def test_the_sequence_is_cut_from_the_plan_s_one_simulation_made_once_per_revision(admin, plan):
    """The sequence, the path the web app draws and a drive's comparison read one simulation: asking for
    the sequence makes it (or takes it from the cache), never a second one."""
    r = admin.post("/api/plans", json={"name": "sequence once", "terrain_id": plan["terrain_id"], "rover": "m2020",
                                       "settings": {"step": 0.25}})
    assert r.status_code == 201, r.text
    pid = r.json()["id"]
    r = admin.put(f"/api/plans/{pid}/waypoints", json={"waypoints": ROUTE}, headers={"If-Match": f'"{r.json()["revision"]}"'})
    assert r.status_code == 200, r.text
    first = admin.get(f"/api/plans/{pid}/sequence")
    assert first.status_code == 200 and first.headers["x-cache"] == "miss"
    simulation = admin.get(f"/api/plans/{pid}/simulation")
    assert simulation.headers["x-cache"] == "hit"  # the one the sequence was cut from
    again = admin.get(f"/api/plans/{pid}/sequence", params={"format": "nav2"})
    assert again.headers["x-cache"] == "hit"


def test_the_client_and_the_command_line_give_the_same_sequence(server, admin, plan):
    with wits.Client(server.url, server.token) as c:
        seq = c.plan_sequence(plan["id"])
        assert isinstance(seq, CommandSequence)
        assert seq == CommandSequence.model_validate(admin.get(f"/api/plans/{plan['id']}/sequence").json())
        path = yaml.safe_load(c.plan_sequence(plan["id"], format="ros_path"))
        assert len(path["poses"]) == len(seq.commands) + 1
        with pytest.raises(wits.InputError) as e:
            c.plan_sequence(plan["id"], format="kml")
        assert e.value.field == "format"
    run = run_wits("plan", "sequence", plan["id"], "--url", server.url, "--token", server.token)
    assert run.returncode == 0, run.stderr
    assert CommandSequence.model_validate_json(run.stdout) == seq


def test_ros_path_and_nav2_are_yaml_in_ros_conventions(admin, plan, tmp_path):
    r = admin.get(f"/api/plans/{plan['id']}/sequence", params={"format": "ros_path"})
    assert r.status_code == 200 and r.headers["content-type"].startswith("application/yaml")
    documented = admin.get("/api/openapi.json").json()["paths"]["/api/plans/{plan_id}/sequence"]["get"]
    yaml_schema = documented["responses"]["200"]["content"]["application/yaml"]["schema"]
    path = yaml.safe_load(r.text)
    jsonschema.validate(path, yaml_schema)  # a YAML mapping, as the fuzzer reads it
    poses = path["poses"]
    last = poses[-1]
    q = last["pose"]["orientation"]
    assert math.degrees(2 * math.atan2(q["z"], q["w"])) == pytest.approx(0.0, abs=1e-6)   # east: ENU yaw 0
    first_turned = poses[1]["pose"]["orientation"]                                          # north: yaw +90
    assert math.degrees(2 * math.atan2(first_turned["z"], first_turned["w"])) == pytest.approx(90.0)
    out = tmp_path / "goal.yaml"
    run = run_wits("plan", "sequence", plan["id"], "--format", "nav2", "-o", out, "--url", admin.base_url,
                   "--token", admin.headers["Authorization"].split()[1])
    assert run.returncode == 0, run.stderr
    goal = yaml.safe_load(out.read_text())
    assert [(p["pose"]["position"]["x"], p["pose"]["position"]["y"]) for p in goal["poses"]] == \
        [(w["x"], w["y"]) for w in ROUTE]


def test_an_unknown_format_is_a_422_naming_format(admin, plan):
    r = admin.get(f"/api/plans/{plan['id']}/sequence", params={"format": "kml"})
    assert r.status_code == 422
    error = r.json()["error"]
    assert error["field"] == "format" and error["code"] and error["message"]
    run = run_wits("plan", "sequence", plan["id"], "--format", "kml", "--url", admin.base_url)
    assert run.returncode != 0


def test_a_plan_without_a_route_is_a_422_naming_waypoints(admin, plan):
    r = admin.post("/api/plans", json={"name": "no route yet", "terrain_id": plan["terrain_id"]})
    empty = r.json()
    r = admin.get(f"/api/plans/{empty['id']}/sequence")
    assert r.status_code == 422 and r.json()["error"]["field"] == "waypoints"
    assert "two" in r.json()["error"]["message"]
    run = run_wits("plan", "sequence", empty["id"], "--url", admin.base_url,
                   "--token", admin.headers["Authorization"].split()[1])
    assert run.returncode == 3 and "waypoints" in run.stderr
    assert admin.get("/api/plans/999999/sequence").status_code == 404


def test_a_new_revision_has_its_own_sequence_and_a_rover_without_a_speed_is_refused(admin, plan):
    r = admin.post("/api/plans", json={"name": "revised", "terrain_id": plan["terrain_id"]})
    p = r.json()
    r = admin.put(f"/api/plans/{p['id']}/waypoints", json={"waypoints": ROUTE[:2]},
                  headers={"If-Match": f'"{p["revision"]}"'})
    first = admin.get(f"/api/plans/{p['id']}/sequence").json()
    assert first["revision"] == r.json()["revision"] and first["start_heading_deg"] is None
    assert [c["kind"] for c in first["commands"]] == ["drive"]       # no start heading: facing the leg
    custom = wits.rovers.get("m2020").model_dump()
    custom.update(key="no-speed", drive_speed_mps=None, turn_rate_deg_s=None)
    r = admin.patch(f"/api/plans/{p['id']}", json={"rover": custom}, headers={"If-Match": f'"{r.json()["revision"]}"'})
    assert r.status_code == 200, r.text
    r = admin.get(f"/api/plans/{p['id']}/sequence")
    assert r.status_code == 422 and r.json()["error"]["field"] == "rover.drive_speed_mps"
