"""Jobs (docs/design.md §8.7): long work in the background, on SQLite and PostgreSQL with two server
processes sharing the queue. 202 with the job, progress to done with a result link, caps (422), a
per-user limit (429), cancel (queued: at once; running: at its next step), who may see a job, and a
server SIGKILLed mid-job: its job is run again by the other process, never left "running"."""
import os
import signal
import time

import pytest

from server import Server, worker, user_on

STALE_S = "6"  # beats come every second: a busy machine must not make a live runner look dead


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def servers(request, tmp_path_factory):
    url = request.getfixturevalue("postgres").new_database() if request.param == "postgresql" else None
    data = tmp_path_factory.mktemp("jobs")
    env = {"WITS_JOB_STALE_S": STALE_S, "WITS_JOBS_PER_USER": "2"}
    started = [Server(data, database_url=url, **env)]
    started.append(Server(data, database_url=url, **env))
    yield started
    for s in started:
        s.stop()


@pytest.fixture(scope="module")
def admin(servers):
    with servers[0].client() as c:
        yield c


def job(size_m, cell_size=1.0, name="job terrain"):
    return {"kind": "synthetic_terrain", "name": name, "seed": 3, "size_m": size_m, "cell_size": cell_size}


def until(client, job_id, done, timeout=120.0):
    """The job once ``done(job)`` holds (polled), or its last state after ``timeout``."""
    deadline = time.monotonic() + timeout
    while True:
        state = client.get(f"/api/jobs/{job_id}").json()
        if done(state) or time.monotonic() > deadline:
            return state
        time.sleep(0.2)


def user_client(server, admin, name, role):
    user_on(admin, name, role, "a long enough password")
    token = admin.post(f"/api/users/{name}/tokens", json={"name": "jobs"}).json()["token"]
    return server.client(token=token)


def test_a_job_runs_to_its_result_and_is_listed(admin):
    r = admin.post("/api/jobs", json=job(60, 0.1, "job small"))
    assert r.status_code == 202 and r.headers["location"] == f"/api/jobs/{r.json()['id']}", r.text
    assert r.json()["state"] in ("queued", "running") and r.json()["progress"] < 1
    done = until(admin, r.json()["id"], lambda j: j["state"] not in ("queued", "running"))
    assert done["state"] == "done" and done["progress"] == 1 and done["attempts"] == 1, done
    terrain = admin.get(done["result_url"]).json()
    assert terrain["status"] == "ready" and terrain["info"]["shape"] == [600, 600] and terrain["name"] == "job small"
    assert r.json()["id"] in [j["id"] for j in admin.get("/api/jobs").json()]


def test_what_one_job_may_ask_for_is_capped(admin):
    for body, field in ((job(2500), "size_m"), (job(2000, 0.2), "cell_size"), ({**job(50), "kind": "nope"}, "kind")):
        r = admin.post("/api/jobs", json=body)
        assert r.status_code == 422 and field in r.json()["error"]["field"], r.text


# A long synthetic job (4096 cells a side, 410 m): ~5 s of generating on an idle machine here (the job's
# first 40 %), in steps of under 0.6 s, so a cancel made while it runs always lands mid-work. (Not a 300 m
# job at 1 m: with a warm cache it ended before its cancel landed. Not the largest, 8192², either: 13 s
# and gigabytes of arrays to show the same, and a cancel lands in its first second.)
LONG = job(409.6, 0.1, "job long")
# A job a SIGKILL catches mid-work: ~2.5 s here (a 350 m terrain at 1 m: its time grows with the area),
# killed as soon as it is seen running (polled every 0.2 s), then run again whole by another process.
KILLED = job(350, 1.0)


def test_the_per_user_limit_and_cancelling_queued_and_running_jobs(admin, servers):
    with user_client(servers[0], admin, "jobs-pat", "planner") as pat:
        first = pat.post("/api/jobs", json=LONG).json()
        second = pat.post("/api/jobs", json=LONG).json()
        third = pat.post("/api/jobs", json=LONG)
        assert third.status_code == 429 and third.json()["error"]["code"] == "rate_limited", third.text
        running = until(pat, first["id"], lambda j: j["state"] == "running")
        assert running["state"] == "running"
        for j in (second, first):
            cancelled = pat.delete(f"/api/jobs/{j['id']}").json()
            assert cancelled["state"] == "cancelled" or cancelled["cancel_requested"], cancelled
        ended = [until(pat, j["id"], lambda s: s["state"] not in ("queued", "running")) for j in (first, second)]
        assert [e["state"] for e in ended] == ["cancelled", "cancelled"], ended
        assert all(e["result"] is None for e in ended)
        assert pat.post("/api/jobs", json=job(20)).status_code == 202  # the limit counts active jobs only


def test_a_synthetic_job_is_cancelled_while_it_generates(admin, servers):
    """Generation runs in steps (terrain/fractal.py, terrain/synthetic.py): a cancel lands within a second
    or two, not when the whole terrain is made (issue 24: it went on for 88-118 s)."""
    started = admin.post("/api/jobs", json=LONG).json()
    running = until(admin, started["id"], lambda j: j["state"] == "running")
    assert running["state"] == "running", running
    asked = time.monotonic()
    admin.delete(f"/api/jobs/{started['id']}").raise_for_status()
    ended = until(admin, started["id"], lambda j: j["state"] not in ("queued", "running"))
    took = time.monotonic() - asked
    assert ended["state"] == "cancelled" and ended["progress"] < 0.4, ended  # still generating (its first 40 %)
    assert took < 5, f"the cancel took {took:.1f} s to land"


def test_a_job_is_its_owners_and_needs_the_role_of_its_work(admin, servers):
    with user_client(servers[0], admin, "jobs-sam", "scientist") as sam, \
            user_client(servers[0], admin, "jobs-pia", "planner") as pia:
        refused = sam.post("/api/jobs", json=job(20))
        assert refused.status_code == 403 and refused.json()["error"]["field"] == "kind"
        mine = pia.post("/api/jobs", json=job(20)).json()
        for method in ("get", "delete"):
            assert getattr(sam, method)(f"/api/jobs/{mine['id']}").status_code == 404
        assert mine["id"] not in [j["id"] for j in sam.get("/api/jobs").json()]
        assert admin.get(f"/api/jobs/{mine['id']}").status_code == 200
    with servers[0].client(token=None) as anonymous:
        assert anonymous.get("/api/jobs").status_code == 401


def test_a_server_killed_mid_job_leaves_it_to_the_other_never_running_for_ever(admin, servers):
    r = admin.post("/api/jobs", json={**KILLED, "name": "job survivor"})
    running = until(admin, r.json()["id"], lambda j: j["state"] == "running")
    assert running["state"] == "running"
    pid = int(running["runner"].split("-")[0])  # "<pid>-<suffix>": the process that runs it
    assert pid in [s.proc.pid for s in servers]
    os.kill(pid, signal.SIGKILL)
    survivor = next(s for s in servers if s.proc.pid != pid)
    with survivor.client() as c:
        done = until(c, r.json()["id"], lambda j: j["state"] not in ("queued", "running"), timeout=180)
    assert done["state"] == "done" and done["attempts"] == 2, done
    killed = next(s for s in servers if s.proc.pid == pid)
    killed.proc.wait(10)
    killed._spawn()  # back for the module's other tests
    killed.wait()



def test_the_client_starts_waits_for_and_cancels_jobs(servers):
    import wits
    from wits.client.jobs import JobFailed

    with wits.Client(servers[0].url, servers[0].token) as c:
        seen = []
        job = c.start_job("synthetic_terrain", name="job by client", size_m=40, cell_size=0.1)
        done = c.wait_job(job.id, timeout=120, poll_s=0.1, on_progress=lambda j: seen.append(j.state))
        assert done.state == "done" and c.terrain(done.result["terrain_id"]).name == "job by client"
        assert seen[-1] == "done" and job.id in [j.id for j in c.jobs()]
        slow = c.start_job("synthetic_terrain", size_m=LONG["size_m"], cell_size=LONG["cell_size"])
        c.cancel_job(slow.id)
        with pytest.raises(JobFailed) as failed:
            c.wait_job(slow.id, timeout=120, poll_s=0.1)
        assert failed.value.job.state == "cancelled"


def test_wits_worker_processes_take_the_jobs_and_a_sigkilled_one_leaves_none_running(request, tmp_path):
    """On PostgreSQL, as docker-compose runs it: the web server runs no jobs (WITS_JOB_RUNNER=0), two
    `wits worker` processes do; one is SIGKILLed mid-job and the other finishes the job."""
    url = request.getfixturevalue("postgres").new_database()
    server = Server(tmp_path, database_url=url, WITS_JOB_RUNNER="0", WITS_JOB_STALE_S=STALE_S)
    env = {**os.environ, "WITS_DATA_DIR": str(tmp_path), "WITS_DATABASE_URL": url, "WITS_JOB_STALE_S": STALE_S,
           "WITS_WORKER_ALIVE_FILE": str(tmp_path / "alive")}

    workers = []
    try:
        with server.client() as c:
            queued = c.post("/api/jobs", json={**KILLED, "name": "job for a worker"}).json()
            assert queued["state"] == "queued"
            workers = [worker(env)]
            # The server runs none: a runner of its own would have taken the job within a fraction of a
            # second (a queued job wakes it), long before the worker has started (a second or two).
            running = until(c, queued["id"], lambda j: j["state"] == "running", timeout=60)
            assert int(running["runner"].split("-")[0]) == workers[0].pid
            workers[0].send_signal(signal.SIGKILL)
            workers[0].wait(10)
            workers.append(worker(env))
            done = until(c, queued["id"], lambda j: j["state"] not in ("queued", "running"), timeout=180)
            assert done["state"] == "done" and done["attempts"] == 2, done
            assert int(done["runner"].split("-")[0]) == workers[1].pid
        workers[1].send_signal(signal.SIGTERM)
        assert workers[1].wait(15) == 0  # a clean stop on SIGTERM
        import psycopg
        from sqlalchemy.engine import make_url

        dsn = make_url(url).set(drivername="postgresql").render_as_string(hide_password=False)
        with psycopg.connect(dsn) as conn:  # it went through the task queue (pgqueuer), picked twice
            picked = conn.execute("SELECT count(*) FROM pgqueuer_log WHERE entrypoint = 'wits_job' "
                                  "AND status = 'picked'").fetchone()[0]
        assert picked >= 2
    finally:
        for w in workers:
            if w.poll() is None:
                w.kill()
        server.stop()


def plan_with_route(client, name):
    terrain = client.get("/api/terrains").json()[0]["id"]
    plan = client.post("/api/plans", json={"name": name, "terrain_id": terrain}).json()
    client.put(f"/api/plans/{plan['id']}/waypoints", headers={"If-Match": f'"v{plan["waypoints_version"]}"'},
               json={"waypoints": [{"x": 10, "y": 50}, {"x": 90, "y": 50}]}).raise_for_status()
    client.post(f"/api/plans/{plan['id']}/hazards", json={"x": 50, "y": 50, "radius": 3}).raise_for_status()
    return plan["id"]


def test_plan_jobs_tell_their_progress_on_the_plan_socket_and_answer_as_the_work_done_at_once(request, servers):
    """Detection and repair as jobs: the result equals the synchronous answer, and the plan's sockets
    (?presence=1) hear {type: job} as it runs and ends. On PostgreSQL the socket's process is not the
    one that runs the job (NOTIFY carries it); on SQLite, one process (the shared server)."""
    import json as jsonlib

    from websockets.sync.client import connect

    from server import shared_server

    single = request.node.callspec.params["servers"] == "sqlite"
    server = shared_server(request, "sqlite") if single else servers[0]
    with server.client() as c:
        pid = plan_with_route(c, "jobs.plan" + request.node.callspec.id)
        url = server.url.replace("http", "ws") + f"/api/plans/{pid}/events?presence=1"
        with connect(url, additional_headers={"Authorization": f"Bearer {server.token}"}, open_timeout=10) as ws:
            for kind, path, body in (("detect", "detect", {}), ("repair", "repair", {"keep_waypoints": False})):
                job = c.post("/api/jobs", json={"kind": kind, "plan_id": pid, **body})
                assert job.status_code == 202, job.text
                told = []
                while not told or told[-1]["state"] not in ("done", "failed", "cancelled"):
                    message = jsonlib.loads(ws.recv(timeout=60))
                    if message.get("type") == "job" and message["job"]["id"] == job.json()["id"]:
                        told.append(message["job"])
                assert told[-1]["state"] == "done" and told[-1]["plan_id"] == pid, told[-1]
                assert "running" in [t["state"] for t in told]
                at_once = c.post(f"/api/plans/{pid}/{path}", json=body).json()
                assert told[-1]["result"] == at_once, kind
        with user_client(server, c, "jobs-vic", "viewer") as vic:
            refused = vic.post("/api/jobs", json={"kind": "repair", "plan_id": pid})
            assert refused.status_code == 403 and "on plan" in refused.json()["error"]["message"]
            c.put(f"/api/plans/{pid}/members/jobs-vic", json={"role": "scientist"}).raise_for_status()
            assert vic.post("/api/jobs", json={"kind": "repair", "plan_id": pid}).status_code == 202
        assert c.post("/api/jobs", json={"kind": "detect", "plan_id": 10**9}).status_code == 404


def test_a_detection_job_tells_its_progress_through_the_work_and_stops_when_cancelled(servers):
    """16 M cells: detection goes band by band, so the job's progress moves inside the work (not only
    0.2 when the terrain is loaded and 1 at the end), and a cancel stops it before the end. The cells are
    4000² of 5 cm (200 m): the detection's work is the same as at 400 m of 10 cm, the generation of the
    terrain 1.4 s instead of 5 s (its rocks are placed by area)."""
    with servers[0].client() as admin:  # a fresh client: a server killed above came back on another port
        detection_progress_and_cancel(admin)


def detection_progress_and_cancel(admin):
    terrain = admin.post("/api/terrains/synthetic", json={"name": "jobs big", "seed": 8, "size_m": 200,
                                                           "cell_size": 0.05}, timeout=300)
    assert terrain.status_code == 201, terrain.text
    plan = admin.post("/api/plans", json={"name": "jobs big plan", "terrain_id": terrain.json()["id"]}).json()

    def watch(job_id, cancel_when=None):
        seen, cancelled = [], False
        while True:
            j = admin.get(f"/api/jobs/{job_id}").json()
            seen.append(j["progress"])
            if cancel_when and not cancelled and cancel_when(j):
                admin.delete(f"/api/jobs/{job_id}")
                cancelled = True
            if j["state"] not in ("queued", "running"):
                return j, seen
            time.sleep(0.05)

    job = admin.post("/api/jobs", json={"kind": "detect", "plan_id": plan["id"]}).json()
    done, seen = watch(job["id"])
    assert done["state"] == "done", done
    assert any(0.2 < p < 1 for p in seen), seen
    job = admin.post("/api/jobs", json={"kind": "detect", "plan_id": plan["id"]}).json()
    # Cancelled as soon as it runs: its progress is told within 0.25 s of moving, and a detection of 16 M cells
    # takes about that long here; the cancel is looked for every 0.25 s and lands at its next band.
    ended, seen = watch(job["id"], cancel_when=lambda j: j["state"] == "running")
    assert ended["state"] == "cancelled" and ended["result"] is None and max(seen) < 1, (ended, seen)
