"""Predicted against executed, slip calibrated, the next sol (issue 25 items 5-7) through the API, on
SQLite and PostgreSQL: drives whose telemetry the test builds with a known offset and slip are
compared with their plan, fitted, predicted from, continued from, and drawn on the terrain's traverse."""
import json
import math

import numpy as np
import pytest

from server import shared_plan_fixtures, user_on

server, admin, terrain = shared_plan_fixtures("calibration.terrain", 31)
SPEED = 0.042  # m2020's drive_speed_mps (rover/presets.py)
PASSWORD = "a long enough password"


def telemetry_csv(x0, y0, length, slip, offset_left, rate_hz=10.0):
    """A drive north from (x0, y0) at m2020's speed for the time its sequence gives ``length``, covering
    (1 − slip) of it, ``offset_left`` metres west (left of north) of the route."""
    t = np.arange(0.0, length / SPEED + 1e-9, 1.0 / rate_hz)
    y = y0 + (1 - slip) * SPEED * t
    rows = ["t_s,x,y,heading_deg"] + [f"{a:.3f},{x0 - offset_left:.4f},{b:.5f},0.0" for a, b in zip(t, y)]
    return ("\n".join(rows) + "\n").encode()


def north_plan(client, terrain_id, name, x0=10.0, y0=5.0, length=8.0):
    plan = client.post("/api/plans", json={"name": name, "terrain_id": terrain_id}).json()
    r = client.put(f"/api/plans/{plan['id']}/waypoints", headers={"If-Match": f'"{plan["revision"]}"'},
                   json={"waypoints": [{"x": x0, "y": y0}, {"x": x0, "y": y0 + length / 2}, {"x": x0, "y": y0 + length}]})
    assert r.status_code == 200, r.text
    return plan["id"]


def import_drive(client, pid, body, sol=None):
    params = {"name": "test drive", **({"sol": str(sol)} if sol is not None else {})}
    r = client.post(f"/api/plans/{pid}/drives", params=params, content=body, headers={"Content-Type": "text/csv"})
    assert r.status_code == 201, r.text
    return r.json()


def test_a_drive_is_compared_with_its_plan_residual_by_residual(admin, terrain):
    pid = north_plan(admin, terrain["id"], "compare plan")
    drive = import_drive(admin, pid, telemetry_csv(10.0, 5.0, 8.0, slip=0.05, offset_left=0.2))
    r = admin.get(f"/api/plans/{pid}/drives/{drive['id']}/comparison")
    assert r.status_code == 200, r.text
    c = r.json()
    assert c["plan_revision"] == drive["plan_revision"] and c["planned_distance_m"] == pytest.approx(8.0)
    assert c["summary"]["cross_m"]["rms"] == pytest.approx(0.2, abs=1e-3)  # west of a northward route: left, +
    t = np.array(c["columns"]["t_s"])
    along = np.array(c["columns"]["along_m"], dtype=float)
    np.testing.assert_allclose(along, -0.05 * SPEED * t, atol=2e-3)  # 5 % short at every instant
    assert c["summary"]["heading_deg"]["rms"] == pytest.approx(0.0, abs=1e-6)
    assert c["summary"]["pitch_deg"]["samples"] == 0  # the file has no attitude: nothing to compare
    assert c["final"]["along_m"] == pytest.approx(-0.4, abs=0.01) and c["final"]["cross_m"] == pytest.approx(0.2, abs=1e-3)
    assert c["final"]["position_error_m"] == pytest.approx(math.hypot(0.4, 0.2), abs=0.01)
    assert admin.get(f"/api/plans/{pid}/drives/999999/comparison").status_code == 404


def test_slip_is_fitted_from_the_drives_and_moves_the_predicted_waypoints(admin, terrain):
    # drives on a terrain of their own plans: the fit pools every drive of the rover on the terrain
    t2 = admin.post("/api/terrains/synthetic", json={"name": "calibration.slip", "seed": 5, "size_m": 40,
                                                    "cell_size": 0.1}).json()
    before = admin.get(f"/api/plans/{north_plan(admin, t2['id'], 'no drives yet')}/slip").json()
    assert before["fitted"] is False and before["model"]["a"] == 0.0 and before["drives"] == 0
    for i, x0 in enumerate((8.0, 14.0, 20.0)):
        pid = north_plan(admin, t2["id"], f"slip drive {i}", x0=x0)
        import_drive(admin, pid, telemetry_csv(x0, 5.0, 8.0, slip=0.1, offset_left=0.0), sol=i + 1)
    r = admin.get(f"/api/plans/{pid}/slip")
    fit = r.json()
    assert fit["fitted"] is True and fit["drives"] == 3 and fit["rover"] == "m2020"
    assert r.headers["x-cache"] == "miss" and admin.get(f"/api/plans/{pid}/slip").headers["x-cache"] == "hit"
    # every measurement says 10 %, whatever the slope: the curve is flat at 0.1
    assert all(s == pytest.approx(0.1, abs=0.01) for s in fit["curve"]["slip"]), fit["curve"]
    assert fit["model"]["sigma"] < 0.01 and sum(fit["binned"]["count"]) == fit["model"]["samples"]
    # the next plan there: 10 % short at each waypoint, and a wider ellipse the farther it goes
    nxt = north_plan(admin, t2["id"], "slip next", x0=26.0)
    r = admin.get(f"/api/plans/{nxt}/prediction")
    assert r.headers["x-cache"] == "hit"  # the same drives, fitted once: any plan there with this rover
    p = r.json()
    wps = p["waypoints"]
    assert [w["index"] for w in wps] == [0, 1, 2] and p["slip"]["drives"] == 3
    assert wps[1]["shortfall_m"] == pytest.approx(0.4, abs=0.02) and wps[2]["shortfall_m"] == pytest.approx(0.8, abs=0.04)
    assert wps[2]["predicted"]["y"] == pytest.approx(13.0 - 0.8, abs=0.04) and wps[2]["predicted"]["x"] == pytest.approx(26.0)
    assert 0 == wps[0]["ellipse"]["semi_major_m"] < wps[1]["ellipse"]["semi_major_m"] < wps[2]["ellipse"]["semi_major_m"]
    # one more drive, slipping 30 %: fitted anew, with it
    import_drive(admin, nxt, telemetry_csv(26.0, 5.0, 8.0, slip=0.3, offset_left=0.0), sol=4)
    r = admin.get(f"/api/plans/{nxt}/prediction")
    assert r.headers["x-cache"] == "miss" and r.json()["slip"]["drives"] == 4
    assert r.json()["waypoints"][2]["shortfall_m"] > wps[2]["shortfall_m"] + 0.1


def test_continue_from_here_starts_the_next_plan_at_the_executed_end(admin, terrain, server):
    pid = north_plan(admin, terrain["id"], "sol 40 plan", x0=12.0)
    h = admin.post(f"/api/plans/{pid}/hazards", json={"x": 20, "y": 20, "radius": 1.5, "comment": "rock"})
    assert h.status_code == 201, h.text
    drive = import_drive(admin, pid, telemetry_csv(12.0, 5.0, 8.0, slip=0.25, offset_left=-0.3), sol=40)
    r = admin.post(f"/api/plans/{pid}/drives/{drive['id']}/continue", json={})
    assert r.status_code == 201, r.text
    nxt = r.json()
    assert r.headers["location"] == f"/api/plans/{nxt['id']}" and nxt["status"] == "draft"
    assert nxt["name"] == "sol 40 plan — next (after sol 40)" and nxt["settings"]["start_heading_deg"] == 0.0
    waypoints = admin.get(f"/api/plans/{nxt['id']}/waypoints").json()["waypoints"]
    assert waypoints == [{"x": pytest.approx(12.3), "y": pytest.approx(5.0 + 0.75 * 8.0, abs=0.01)}]
    hazards = admin.get(f"/api/plans/{nxt['id']}/hazards").json()
    assert [(z["x"], z["y"], z["radius"], z["comment"]) for z in hazards] == [(20, 20, 1.5, "rock")]
    history = admin.get(f"/api/plans/{nxt['id']}/history").json()
    assert [e["revision"] for e in history] == [1]  # one revision: the start and the hazards together
    # a viewer may read the drive but not make plans
    user_on(admin, "vic.cal", "viewer", PASSWORD)
    token = admin.post("/api/users/vic.cal/tokens", json={"name": "cal"}).json()["token"]
    with server.client(token=token) as viewer:
        assert viewer.get(f"/api/plans/{pid}/drives/{drive['id']}/comparison").status_code == 200
        r = viewer.post(f"/api/plans/{pid}/drives/{drive['id']}/continue", json={})
        assert r.status_code == 403, r.text


def test_the_traverse_shows_every_drive_on_the_terrain_by_plan_and_sol(admin, terrain):
    t3 = admin.post("/api/terrains/synthetic", json={"name": "calibration.traverse", "seed": 6, "size_m": 40,
                                                    "cell_size": 0.1}).json()
    a = north_plan(admin, t3["id"], "traverse A", x0=8.0)
    b = north_plan(admin, t3["id"], "traverse B", x0=16.0)
    da = import_drive(admin, a, telemetry_csv(8.0, 5.0, 8.0, 0.0, 0.0), sol=7)
    db = import_drive(admin, b, telemetry_csv(16.0, 5.0, 8.0, 0.0, 0.0), sol=8)
    tracks = admin.get(f"/api/terrains/{t3['id']}/traverse").json()
    assert [(t["drive_id"], t["plan_name"], t["sol"]) for t in tracks] == [(da["id"], "traverse A", 7), (db["id"], "traverse B", 8)]
    assert tracks[0]["x"][0] == 8.0 and tracks[0]["y"][-1] == pytest.approx(13.0, abs=0.005)  # the last 0.1 s sample
    assert len(tracks[0]["x"]) <= 2000
    assert admin.get("/api/terrains/999999/traverse").status_code == 404


def test_the_client_and_wits_drive_compare_give_the_same_comparison(admin, terrain, server):
    import wits
    from cli_run import run_wits

    pid = north_plan(admin, terrain["id"], "compare by client", x0=30.0)
    drive = import_drive(admin, pid, telemetry_csv(30.0, 5.0, 8.0, slip=0.05, offset_left=-0.1), sol=3)
    with wits.Client(server.url, server.token) as c:
        got = c.compare_drive(pid, drive["id"])
        assert got.summary["cross_m"].rms == pytest.approx(0.1, abs=1e-3) and got.final.cross_m == pytest.approx(-0.1, abs=1e-3)
        cross = np.asarray(got.columns["cross_m"], dtype=float)
        assert np.allclose(cross, -0.1, atol=1e-3)  # east of a northward route: right, −
        summary, columns, _table = c.compare_drive_columns(pid, drive["id"])
        assert summary.final == got.final and summary.summary == got.summary
        np.testing.assert_allclose(columns["cross_m"], cross, atol=1e-6)
        assert np.isnan(columns["pitch_deg"]).all()  # null in the stream: NaN in numpy, as the JSON's None
        assert c.slip_fit(pid).rover == "m2020" and len(c.prediction(pid).waypoints) == 3
        assert [t.drive_id for t in c.traverse(terrain["id"])].count(drive["id"]) == 1
        nxt = c.continue_from(pid, drive["id"], name="sol 4 plan")
        assert nxt.name == "sol 4 plan" and nxt.settings.start_heading_deg == 0.0
    env = {"WITS_URL": server.url, "WITS_TOKEN": server.token}
    table = run_wits("drive", "compare", str(pid), str(drive["id"]), **env)
    assert table.returncode == 0, table.stderr
    rows = {line.split()[0]: line.split() for line in table.stdout.splitlines()[2:-1]}
    assert float(rows["cross_m"][1]) == pytest.approx(0.1, abs=1e-3) and rows["pitch_deg"][1] == "-"
    assert "final position error" in table.stdout.splitlines()[-1]
    as_json = run_wits("drive", "compare", str(pid), str(drive["id"]), "--json", **env)
    assert json.loads(as_json.stdout)["final"] == got.final.model_dump(mode="json")
    missing = run_wits("drive", "compare", str(pid), "999999", **env)
    assert missing.returncode == 3 and "no drive 999999" in missing.stderr, missing.stderr
