"""A plan's status and approval (docs/approval.md), on SQLite and PostgreSQL: draft → approved (a
planner names the current revision) → sent (a drive job) → executed; an edit makes a draft again,
in the history and on the event socket; stale and unapproved revisions are refused; roles; racing
approvals and sends; the storage rule the drive's telemetry calls (mark_executed); migration 0009."""
import json
import threading
import time

import pytest
import sqlalchemy as sa
from alembic import command
from websockets.sync.client import connect

import wits.storage.db as db
from server import shared_plan_fixtures, user_on
from test_migrations import config

server, admin, terrain = shared_plan_fixtures("status.terrain", 11)
PASSWORD = "a long enough password"


@pytest.fixture(scope="module")
def users(server, admin):
    """Role name -> an httpx client of that user (user names of this module's own: the server is shared);
    "cora.st" is a viewer made planner on each plan."""
    clients = {}
    for name, role in (("sam.st", "scientist"), ("pia.st", "planner"), ("val.st", "viewer"), ("cora.st", "viewer")):
        user_on(admin, name, role, PASSWORD)
        token = admin.post(f"/api/users/{name}/tokens", json={"name": "status"}).json()["token"]
        clients[name] = server.client(token=token)
    yield clients
    for c in clients.values():
        c.close()


@pytest.fixture
def plan(admin, terrain, users):
    r = admin.post("/api/plans", json={"name": "status plan", "terrain_id": terrain["id"]})
    assert r.status_code == 201, r.text
    plan = r.json()
    assert admin.put(f"/api/plans/{plan['id']}/members/cora.st", json={"role": "planner"}).status_code == 200
    r = admin.put(f"/api/plans/{plan['id']}/waypoints", json={"waypoints": [{"x": 5, "y": 5}, {"x": 15, "y": 8}]},
                  headers={"If-Match": f'"{plan["revision"]}"'})
    assert r.status_code == 200, r.text
    return admin.get(f"/api/plans/{plan['id']}").json()


def status(client, plan_id):
    r = client.get(f"/api/plans/{plan_id}/status")
    assert r.status_code == 200, r.text
    return r.json()


def approve(client, plan_id, revision):
    return client.post(f"/api/plans/{plan_id}/approval", json={"revision": revision})


def send(client, plan_id, revision):
    """Send; a drive job it made is cancelled at once: driving the simulated rover is the drive tests'
    business, and a drive left running would fill the sender's job limit (a later send's 429)."""
    r = client.post(f"/api/plans/{plan_id}/send", json={"revision": revision})
    if r.status_code == 202:
        assert client.delete(f"/api/jobs/{r.json()['job']['id']}").status_code == 200
    return r


def error(r, status_code):
    assert r.status_code == status_code, r.text
    return r.json()["error"]


def test_a_plan_starts_a_draft_and_everyone_on_it_sees_its_status(plan, users):
    for who in ("val.st", "sam.st", "pia.st"):
        s = status(users[who], plan["id"])
        assert (s["status"], s["revision"], s["approved_revision"], s["sendable"]) == \
            ("draft", plan["revision"], None, False)
    assert plan["status"] == "draft" and plan["approved_by"] is None


def test_a_planner_approves_the_current_revision_only(plan, users):
    pid, rev = plan["id"], plan["revision"]
    e = error(approve(users["pia.st"], pid, rev - 1), 409)
    assert (e["code"], e["field"], e["current_revision"]) == ("stale_revision", "revision", rev)
    assert status(users["pia.st"], pid)["status"] == "draft"  # a refused approval changed nothing
    r = approve(users["pia.st"], pid, rev)
    assert r.status_code == 200, r.text
    s = r.json()
    assert (s["status"], s["approved_revision"], s["approved_by"], s["revision"], s["sendable"]) == \
        ("approved", rev, "pia.st", rev, True)
    got = users["val.st"].get(f"/api/plans/{pid}").json()  # the plan's own form says it too, at the same revision
    assert (got["status"], got["approved_revision"], got["approved_by"], got["revision"]) == \
        ("approved", rev, "pia.st", rev)
    state = users["val.st"].get(f"/api/plans/{pid}/state").json()
    assert state["plan"]["status"] == "approved"
    e = error(approve(users["cora.st"], pid, rev), 409)  # approved already: no second approver
    assert (e["code"], e["plan_status"]) == ("wrong_status", "approved")
    assert status(users["val.st"], pid)["approved_by"] == "pia.st"


def test_roles_viewers_and_scientists_may_not_approve_withdraw_or_send(plan, users):
    pid, rev = plan["id"], plan["revision"]
    for who in ("sam.st", "val.st"):
        assert error(approve(users[who], pid, rev), 403)["code"] == "forbidden"
    assert approve(users["cora.st"], pid, rev).status_code == 200  # a viewer made planner on this plan may
    for who in ("sam.st", "val.st"):
        assert users[who].delete(f"/api/plans/{pid}/approval").status_code == 403
        assert send(users[who], pid, rev).status_code == 403
    assert status(users["val.st"], pid)["status"] == "approved"


def test_an_edit_after_approval_returns_the_plan_to_draft_in_the_history_and_live(server, plan, users):
    pid, rev = plan["id"], plan["revision"]
    assert approve(users["pia.st"], pid, rev).status_code == 200
    url = server.url.replace("http", "ws") + f"/api/plans/{pid}/events"
    with connect(url, additional_headers={"Authorization": f"Bearer {server.token}"}, open_timeout=10) as ws:
        r = users["sam.st"].post(f"/api/plans/{pid}/hazards", json={"x": 10, "y": 10, "radius": 1, "comment": "rock"})
        assert r.status_code == 201, r.text
        kinds = {}
        while set(kinds) != {"plan_status", "hazard_added"}:
            event = json.loads(ws.recv(timeout=10))
            kinds[event["kind"]] = event
    told = kinds["plan_status"]
    assert told["revision"] == rev + 1 and told["author"] == "sam.st" and told["payload"]["change"] == "edited"
    assert told["payload"]["status"]["status"] == "draft" and told["payload"]["approved_revision"] == rev
    s = status(users["pia.st"], pid)
    assert (s["status"], s["approved_revision"], s["approved_by"], s["revision"]) == ("draft", None, None, rev + 1)
    history = users["val.st"].get(f"/api/plans/{pid}/history").json()
    words = [(h["revision"], h["author"], h["summary"]) for h in history]
    assert (rev + 1, "sam.st", f"back to draft: revision {rev} was approved, this change needs a new approval") in words
    assert (rev, "pia.st", f"approved revision {rev}") in words
    # The change that made the revision is still the hazard's (a conflict's "changed by" names sam).
    assert [h for h in history if h["revision"] == rev + 1][0]["kind"] == "hazard_added"


@pytest.mark.parametrize("edit", ["settings", "name", "waypoints"])
def test_every_kind_of_edit_ends_the_approval(plan, admin, edit):
    pid, rev = plan["id"], plan["revision"]
    assert approve(admin, pid, rev).status_code == 200
    if edit == "waypoints":
        r = admin.put(f"/api/plans/{pid}/waypoints", json={"waypoints": [{"x": 6, "y": 5}, {"x": 15, "y": 8}]},
                      headers={"If-Match": f'"{rev}"'})
    else:
        body = {"settings": {**plan["settings"], "step": 0.25}} if edit == "settings" else {"name": "renamed"}
        r = admin.patch(f"/api/plans/{pid}", json=body, headers={"If-Match": f'"{rev}"'})
    assert r.status_code == 200, r.text
    assert status(admin, pid)["status"] == "draft"


def test_withdrawing_an_approval_makes_a_draft_and_only_an_approval_can_be_withdrawn(plan, users):
    pid, rev = plan["id"], plan["revision"]
    e = error(users["pia.st"].delete(f"/api/plans/{pid}/approval"), 409)
    assert (e["code"], e["plan_status"]) == ("wrong_status", "draft")
    assert approve(users["pia.st"], pid, rev).status_code == 200
    r = users["cora.st"].delete(f"/api/plans/{pid}/approval")
    assert r.status_code == 200 and r.json()["status"] == "draft" and r.json()["approved_by"] is None
    assert status(users["val.st"], pid)["revision"] == rev  # no edit: the revision stays
    history = users["val.st"].get(f"/api/plans/{pid}/history").json()
    assert history[0]["summary"] == f"withdrew the approval of revision {rev}" and history[0]["author"] == "cora.st"


def test_only_the_approved_current_revision_is_sent_as_one_drive_job(plan, users, admin):
    pid, rev = plan["id"], plan["revision"]
    e = error(send(users["pia.st"], pid, rev), 409)  # a draft
    assert (e["code"], e["plan_status"]) == ("wrong_status", "draft")
    assert approve(users["pia.st"], pid, rev).status_code == 200
    e = error(send(users["pia.st"], pid, rev - 1), 409)  # not the approved revision
    assert (e["code"], e["current_revision"]) == ("stale_revision", rev)
    r = send(users["pia.st"], pid, rev)
    assert r.status_code == 202, r.text
    body = r.json()
    job = body["job"]
    assert r.headers["location"] == f"/api/jobs/{job['id']}"
    assert (job["kind"], job["params"], job["plan_id"]) == ("drive", {"plan_id": pid, "revision": rev}, pid)
    s = body["status"]
    assert (s["status"], s["sent_revision"], s["sent_job_id"], s["approved_revision"], s["sendable"]) == \
        ("sent", rev, job["id"], rev, False)
    e = error(send(users["cora.st"], pid, rev), 409)  # sent already
    assert (e["code"], e["plan_status"]) == ("wrong_status", "sent")
    e = error(users["pia.st"].delete(f"/api/plans/{pid}/approval"), 409)  # a sent plan's approval stays
    assert e["plan_status"] == "sent"
    # The drive, cancelled (send() above), leaves the plan sent: only a drive's telemetry executes it.
    deadline = time.monotonic() + 60
    while (done := users["pia.st"].get(f"/api/jobs/{job['id']}").json())["state"] in ("queued", "running"):
        assert time.monotonic() < deadline, done
        time.sleep(0.1)
    assert done["state"] == "cancelled", done
    assert status(users["val.st"], pid)["status"] == "sent"
    history = users["val.st"].get(f"/api/plans/{pid}/history").json()
    assert history[0]["summary"] == f"sent revision {rev} to the rover (job {job['id']})"


def test_a_drive_job_cannot_be_made_past_the_approval(plan, admin):
    r = admin.post("/api/jobs", json={"kind": "drive", "plan_id": plan["id"], "revision": plan["revision"]})
    assert r.status_code == 422, r.text


def test_an_edit_of_a_sent_plan_makes_a_draft_that_keeps_what_was_sent(plan, admin):
    pid, rev = plan["id"], plan["revision"]
    assert approve(admin, pid, rev).status_code == 200
    job_id = send(admin, pid, rev).json()["job"]["id"]
    r = admin.patch(f"/api/plans/{pid}", json={"name": "next sol"}, headers={"If-Match": f'"{rev}"'})
    assert r.status_code == 200, r.text
    s = status(admin, pid)
    assert (s["status"], s["sent_revision"], s["sent_job_id"], s["approved_revision"]) == ("draft", rev, job_id, None)
    assert error(send(admin, pid, rev + 1), 409)["code"] == "wrong_status"  # the new revision needs its approval


def test_the_client_and_the_command_line_approve_and_send(server, plan, users):
    from cli_run import run_wits

    import wits
    from wits.errors import ConflictError, StatusConflict

    pid, rev = plan["id"], plan["revision"]
    token = users["pia.st"].headers["authorization"].split()[1]
    with wits.Client(server.url, token) as client:
        assert client.status(pid).status == "draft"
        with pytest.raises(ConflictError) as stale:
            client.approve(pid, rev + 1)
        assert stale.value.code == "stale_revision" and stale.value.current_revision == rev
        approved = client.approve(pid, rev)
        assert (approved.status, approved.approved_by, approved.sendable) == ("approved", "pia.st", True)
        assert client.withdraw_approval(pid).status == "draft"
        with pytest.raises(StatusConflict) as refused:
            client.send(pid, rev)
        assert refused.value.plan_status == "draft" and refused.value.code == "wrong_status"
        env = {"WITS_URL": server.url, "WITS_TOKEN": token}
        done = run_wits("plan", "approve", pid, "--revision", rev, **env)
        assert done.returncode == 0 and f"revision {rev} approved by pia.st" in done.stderr, done
        done = run_wits("plan", "send", pid, "--revision", rev, **env)
        assert done.returncode == 0, done
        assert client.cancel_job(int(done.stdout)).kind == "drive"  # see send()
        sent = client.status(pid)
        assert (sent.status, sent.sent_job_id) == ("sent", int(done.stdout))
        again = run_wits("plan", "send", pid, "--revision", rev, **env)
        assert again.returncode == 3 and "only an approved revision can be sent" in again.stderr, again


def race(calls):
    """Run ``calls`` at the same moment on threads; their responses."""
    barrier = threading.Barrier(len(calls))
    out = [None] * len(calls)

    def run(i, call):
        barrier.wait()
        out[i] = call()

    threads = [threading.Thread(target=run, args=(i, c)) for i, c in enumerate(calls)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    return out


def test_racing_approvals_and_sends_do_not_both_win(plan, users, admin):
    pid, rev = plan["id"], plan["revision"]
    for _ in range(3):
        answers = race([lambda: approve(users["pia.st"], pid, rev), lambda: approve(users["cora.st"], pid, rev)])
        codes = sorted(a.status_code for a in answers)
        assert codes == [200, 409], [a.text for a in answers]
        winner = next(a for a in answers if a.status_code == 200).json()["approved_by"]
        assert status(admin, pid)["approved_by"] == winner
        assert admin.delete(f"/api/plans/{pid}/approval").status_code == 200
    # An approval racing an edit: either the edit came first (the approval of the old revision is stale)
    # or the approval did (the edit ends it); never an approved plan at a revision nobody approved.
    answers = race([lambda: approve(users["pia.st"], pid, rev),
                    lambda: admin.patch(f"/api/plans/{pid}", json={"name": "raced"}, headers={"If-Match": f'"{rev}"'})])
    assert answers[1].status_code == 200, answers[1].text
    s = status(admin, pid)
    assert (s["status"], s["revision"]) == ("draft", rev + 1), s
    rev += 1
    assert approve(users["pia.st"], pid, rev).status_code == 200
    answers = race([lambda: send(users["pia.st"], pid, rev), lambda: send(users["cora.st"], pid, rev)])
    assert sorted(a.status_code for a in answers) == [202, 409], [a.text for a in answers]
    drives = [j for j in admin.get("/api/jobs").json() if j["kind"] == "drive" and j["plan_id"] == pid]
    assert len(drives) == 1 and status(admin, pid)["sent_job_id"] == drives[0]["id"]


# -- the storage rules, on the database itself: what the drive's telemetry calls, and migration 0009 --

@pytest.fixture(params=["sqlite", "postgresql"])
def database(request, tmp_path):
    """The URL of an empty database, migrated to 0008."""
    url = request.getfixturevalue("postgres").new_database() if request.param == "postgresql" \
        else f"sqlite:///{tmp_path / 'status.db'}"
    command.upgrade(config(url), "0008")
    return url


def test_migration_0009_makes_every_plan_a_draft_and_goes_back(database):
    engine = sa.create_engine(database)
    with engine.begin() as conn:
        conn.execute(sa.text("INSERT INTO terrains (id, name, kind, params, info, created_at, status, progress, "
                             "version) VALUES (1, 't', 'synthetic', '{}', '{}', '2026-01-01', 'ready', 1, 'v')"))
        conn.execute(sa.text("INSERT INTO plans (id, name, terrain_id, rover, settings, waypoints, revision, "
                             "created_at, updated_at) VALUES (7, 'p', 1, '{}', '{}', '[]', 4, '2026-01-01', "
                             "'2026-01-01')"))
        conn.execute(sa.text("INSERT INTO hazards (plan_id, x, y, radius, comment, source, author, created_at, "
                             "updated_at) VALUES (7, 1, 2, 1, '', 'manual', 'a', '2026-01-01', '2026-01-01')"))
    engine.dispose()
    db.migrate(database)
    engine = sa.create_engine(database)
    with engine.connect() as conn:
        row = conn.execute(sa.text("SELECT status, approved_revision, sent_revision FROM plans")).one()
        assert tuple(row) == ("draft", None, None)
    engine.dispose()
    command.downgrade(config(database), "0008")
    engine = sa.create_engine(database)
    with engine.connect() as conn:
        assert "status" not in {c["name"] for c in sa.inspect(conn).get_columns("plans")}
        assert conn.execute(sa.text("SELECT count(*) FROM hazards")).scalar() == 1  # nothing cascaded away
    engine.dispose()


def test_mark_executed_marks_the_revision_sent_and_nothing_else(database):
    from types import SimpleNamespace

    from wits.plans import status as rules
    from wits.storage import plans as store

    db.migrate(database)
    engine = db.make_engine(database)
    sessions = db.session_factory(engine)
    pia = SimpleNamespace(username="pia.st")
    with sessions.begin() as s:
        terrain = store.add_terrain(s, name="t", kind="synthetic", params={}, info={}, status="ready")
        plan = store.add_plan(s, name="p", terrain_id=terrain.id, rover={"key": "m2020"}, settings={}, waypoints=[])
        pid = plan.id
        assert rules.mark_executed(s, pid, 1) is None  # never sent: nothing to mark
        rules.approve(s, plan, 1, pia)
        rules.claim_send(s, plan, 1)
        rules.sent(s, plan, 99, "pia.st")
        assert rules.mark_executed(s, pid, 2) is None  # telemetry of a revision that was not sent
        assert plan.status == "sent"
        event = rules.mark_executed(s, pid, 1, author="tele.st")
        assert (event.kind, event.author, event.payload["status"]["status"]) == ("plan_status", "tele.st", "executed")
        assert plan.status == "executed" and plan.executed_at is not None and plan.sent_job_id == 99
        # Sent again after an edit, then edited before its telemetry came: executed_at, but a draft it stays.
        store.bump_revision(s, plan, None)
        rules.after_edit(s, plan, "pia.st")
        rules.approve(s, plan, 2, pia)
        rules.claim_send(s, plan, 2)
        rules.sent(s, plan, 100, "pia.st")
        store.bump_revision(s, plan, None)
        rules.after_edit(s, plan, "pia.st")
        assert (plan.status, plan.executed_at) == ("draft", None)
        assert rules.mark_executed(s, pid, 2) is not None
        assert plan.status == "draft" and plan.executed_at is not None and plan.sent_revision == 2
    engine.dispose()
