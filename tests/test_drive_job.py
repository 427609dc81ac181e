"""Sending a plan drives the simulated rover (issue 25 item 3): the ``drive`` job runs the sent revision's
command sequence on the MuJoCo rover, tells its progress, stores the telemetry as the plan's drive and
makes the plan executed; a cancel stores nothing; a SIGKILLed worker's drive is driven again by another.
On SQLite and PostgreSQL."""
import math
import os
import signal
import time

import pytest

from server import Server, poll, shared_plan_fixtures, worker

server, admin, terrain = shared_plan_fixtures("drive.job.terrain", 23)

# 1.5 m north, a quarter turn, 1 m east: about 125 s of driving (65 s of it the turn), which the
# simulation takes 7 s of a core to drive on the 0.1 m terrain.
ROUTE = [{"x": 10.0, "y": 10.0}, {"x": 10.0, "y": 11.5}, {"x": 11.0, "y": 11.5}]
STALE_S = "6"


def approved_plan(client, terrain_id, name, route=ROUTE, start_heading=0.0):
    plan = client.post("/api/plans", json={"name": name, "terrain_id": terrain_id}).json()
    pid = plan["id"]
    r = client.patch(f"/api/plans/{pid}", headers={"If-Match": f'"{plan["revision"]}"'},
                     json={"settings": {**plan["settings"], "start_heading_deg": start_heading}})
    assert r.status_code == 200, r.text
    r = client.put(f"/api/plans/{pid}/waypoints", json={"waypoints": route},
                   headers={"If-Match": f'"{r.json()["revision"]}"'})
    assert r.status_code == 200, r.text
    revision = client.get(f"/api/plans/{pid}").json()["revision"]
    assert client.post(f"/api/plans/{pid}/approval", json={"revision": revision}).status_code == 200
    return pid, revision


def send(client, pid, revision):
    r = client.post(f"/api/plans/{pid}/send", json={"revision": revision})
    assert r.status_code == 202, r.text
    return r.json()["job"]


def test_a_sent_plan_is_driven_by_the_simulated_rover_and_becomes_executed(admin, terrain):
    pid, revision = approved_plan(admin, terrain["id"], "drive job plan")
    job = send(admin, pid, revision)
    seen = set()

    def finished(j):
        seen.add(round(j["progress"], 2))
        return j["state"] not in ("queued", "running")

    done = poll(admin, f"/api/jobs/{job['id']}", finished)
    assert done["state"] == "done", done
    assert len([p for p in seen if 0 < p < 1]) >= 2  # it told its progress on the way
    drive_id = done["result"]["drive_id"]
    assert done["result_url"] == f"/api/plans/{pid}/drives/{drive_id}"
    status = admin.get(f"/api/plans/{pid}/status").json()
    assert status["status"] == "executed" and status["sent_revision"] == revision
    drive = admin.get(done["result_url"]).json()
    assert drive["source"] == "simulation" and drive["plan_revision"] == revision
    assert drive["created_by"] == "admin"  # who sent it
    cols = drive["columns"]
    t = cols["t_s"]
    assert len(t) / (t[-1] - t[0]) >= 9.9  # telemetry at 10 Hz
    for name in ("z", "roll_deg", "pitch_deg", "rocker_left_deg", "bogie_right_deg",
                 "wheel_rate_left_front_deg_s", "slip_right_rear"):
        assert any(v is not None for v in cols[name]), name
    # It drove 1.5 m north, turned clockwise to east, drove 1 m: it ends near (11, 11.5) facing east. The
    # odometry counts the wheels' turns, so on the rough 0.1 m terrain it falls short by its slip
    # (up to a fifth here), and never goes long by more than the wheels' skid (a few centimetres).
    north, east = max(cols["y"]) - 10.0, cols["x"][-1] - 10.0
    assert 0.8 * 1.5 < north <= 1.55 and 0.8 * 1 < east <= 1.05, (north, east)
    assert abs((cols["heading_deg"][-1] - 90.0 + 180) % 360 - 180) < 3.0
    assert abs(cols["x"][len(t) // 4] - 10.0) < 0.1  # it followed the L, not a diagonal


def test_an_edit_after_sending_does_not_change_what_the_rover_drives(admin, terrain):
    pid, revision = approved_plan(admin, terrain["id"], "drive job edited", route=ROUTE[:2])
    job = send(admin, pid, revision)
    plan = admin.get(f"/api/plans/{pid}").json()
    r = admin.put(f"/api/plans/{pid}/waypoints", headers={"If-Match": f'"{plan["revision"]}"'},
                  json={"waypoints": [{"x": 10, "y": 10}, {"x": 16, "y": 10}]})
    assert r.status_code == 200, r.text
    done = poll(admin, f"/api/jobs/{job['id']}", lambda j: j["state"] not in ("queued", "running"))
    assert done["state"] == "done", done
    cols = admin.get(done["result_url"]).json()["columns"]
    assert math.dist((cols["x"][-1], cols["y"][-1]), (10.0, 11.5)) < 0.3  # the sent route, north
    assert admin.get(done["result_url"]).json()["plan_revision"] == revision


def test_a_cancelled_drive_stores_no_telemetry_and_leaves_the_plan_sent(admin, terrain):
    long_route = [{"x": 5.0, "y": 5.0}, {"x": 5.0, "y": 35.0}]
    pid, revision = approved_plan(admin, terrain["id"], "drive job cancelled", route=long_route)
    job = send(admin, pid, revision)
    running = poll(admin, f"/api/jobs/{job['id']}", lambda j: j["state"] == "running" and j["progress"] >= 0.1)
    assert running["state"] == "running", running
    asked = time.monotonic()
    assert admin.delete(f"/api/jobs/{job['id']}").status_code in (200, 202)
    done = poll(admin, f"/api/jobs/{job['id']}", lambda j: j["state"] not in ("queued", "running"), timeout=30)
    assert done["state"] == "cancelled" and time.monotonic() - asked < 10, done
    assert admin.get(f"/api/plans/{pid}/drives").json() == []
    assert admin.get(f"/api/plans/{pid}/status").json()["status"] == "sent"


def test_a_sigkilled_worker_s_drive_is_driven_again_by_another(request, tmp_path):
    """As docker-compose runs it (PostgreSQL, the web server runs no jobs, `wits worker`s do)."""
    url = request.getfixturevalue("postgres").new_database()
    web = Server(tmp_path, database_url=url, WITS_JOB_RUNNER="0", WITS_JOB_STALE_S=STALE_S, WITS_DEMO_PLAN="0")
    env = {**os.environ, "WITS_DATA_DIR": str(tmp_path), "WITS_DATABASE_URL": url, "WITS_JOB_STALE_S": STALE_S}

    workers = []
    try:
        with web.client() as c:
            t = c.post("/api/terrains/synthetic", json={"name": "kill", "seed": 4, "size_m": 40, "cell_size": 0.1})
            pid, revision = approved_plan(c, t.json()["id"], "drive job killed",
                                          route=[{"x": 5.0, "y": 5.0}, {"x": 5.0, "y": 9.0}])
            job = send(c, pid, revision)
            workers = [worker(env)]
            running = poll(c, f"/api/jobs/{job['id']}", lambda j: j["state"] == "running" and j["progress"] > 0.1,
                            timeout=90)
            assert int(running["runner"].split("-")[0]) == workers[0].pid, running
            workers[0].send_signal(signal.SIGKILL)
            workers[0].wait(10)
            workers.append(worker(env))
            done = poll(c, f"/api/jobs/{job['id']}", lambda j: j["state"] not in ("queued", "running"), timeout=240)
            assert done["state"] == "done" and done["attempts"] == 2, done
            assert [d["id"] for d in c.get(f"/api/plans/{pid}/drives").json()] == [done["result"]["drive_id"]]
            assert c.get(f"/api/plans/{pid}/status").json()["status"] == "executed"
    finally:
        for w in workers:
            if w.poll() is None:
                w.kill()
        web.stop()
