"""A plan's executed drives over a real server, on SQLite and PostgreSQL: every format in (multipart and
raw), listed, read back as JSON and as Arrow with the values written, told live on the plan's event
socket, the roles, and bad files refused naming the line or topic with nothing stored."""
import json
import math
import socket

import numpy as np
import pytest
from websockets.sync.client import connect

from bag_writer import joint_state, odometry, quaternion, write_bag
from server import shared_plan_fixtures, user_on
from wits.plans.columnar import from_arrow
from wits.telemetry import from_columns, to_csv, to_jsonl

ARROW = "application/vnd.apache.arrow.stream"


server, admin, terrain = shared_plan_fixtures("drives.terrain", 3, cell_size=0.2)


@pytest.fixture(scope="module")
def users(server, admin):
    """Tokens of a viewer, a scientist, and a viewer made scientist on the plan (``plan_member``)."""
    out = {}
    for role in ("viewer", "scientist"):
        name = f"drives-{role}"
        user_on(admin, name, role, "a long password")
        out[role] = admin.post(f"/api/users/{name}/tokens", json={"name": "t"}).json()["token"]
    user_on(admin, "drives-member", "viewer", "a long password")
    out["member"] = admin.post("/api/users/drives-member/tokens", json={"name": "t"}).json()["token"]
    return out


@pytest.fixture
def plan(admin, terrain):
    p = admin.post("/api/plans", json={"name": "drives", "terrain_id": terrain["id"]}).json()
    admin.put(f"/api/plans/{p['id']}/members/drives-member", json={"role": "scientist"})
    return p


def columns(n=40):
    t = np.arange(n) / 10.0
    return {"t_s": t, "x": 5 + 0.04 * t, "y": 5 + 0.03 * t, "heading_deg": np.full(n, math.degrees(math.atan2(4, 3))),
            "z": np.where(np.arange(n) == 7, np.nan, 1.0), "pitch_deg": np.linspace(0, 2, n),
            "wheel_rate_left_front_deg_s": np.full(n, 8.7)}


def as_client(server, token):
    return server.client(token)


def test_a_csv_drive_is_stored_listed_and_read_back_as_written(server, admin, plan):
    tel = from_columns(columns())
    pid = plan["id"]
    r = admin.post(f"/api/plans/{pid}/drives", params={"name": "sol 12 drive", "sol": "12", "source": "rover"},
                   content=to_csv(tel), headers={"Content-Type": "text/csv"})
    assert r.status_code == 201, r.text
    drive = r.json()
    assert r.headers["location"] == f"/api/plans/{pid}/drives/{drive['id']}"
    assert {k: drive[k] for k in ("name", "sol", "source", "format", "samples", "created_by", "plan_revision")} == \
        {"name": "sol 12 drive", "sol": 12, "source": "rover", "format": "csv", "samples": 40, "created_by": "admin",
         "plan_revision": plan["revision"]}
    assert drive["duration_s"] == pytest.approx(3.9) and drive["distance_m"] == pytest.approx(0.05 * 3.9)
    assert drive["end"] == {"t_s": 3.9, "x": tel["x"][-1], "y": tel["y"][-1], "heading_deg": tel["heading_deg"][-1]}
    assert drive["column_names"] == ["t_s", "x", "y", "heading_deg", "z", "pitch_deg", "wheel_rate_left_front_deg_s"]
    listed = admin.get(f"/api/plans/{pid}/drives").json()
    assert [d["id"] for d in listed] == [drive["id"]] and listed[0] == drive
    detail = admin.get(r.headers["location"]).json()
    assert {k: v for k, v in detail.items() if k != "columns"} == drive
    assert set(detail["columns"]) == set(drive["column_names"])
    for name, values in detail["columns"].items():
        np.testing.assert_array_equal(np.array(values, dtype=float), tel[name], err_msg=name)
    assert detail["columns"]["z"][7] is None
    arrow = admin.get(r.headers["location"], headers={"Accept": ARROW})
    assert arrow.headers["content-type"] == ARROW
    assert from_arrow(arrow.content) == detail  # the same answer, decoded


def test_jsonl_by_multipart_and_a_bag_as_the_raw_body(server, admin, plan):
    pid = plan["id"]
    tel = from_columns(columns(20))
    r = admin.post(f"/api/plans/{pid}/drives", files={"file": ("day2.jsonl", to_jsonl(tel).encode())},
                   data={"sol": "13"})
    assert r.status_code == 201, r.text
    assert (r.json()["name"], r.json()["format"], r.json()["sol"]) == ("day2", "jsonl", 13)
    q = quaternion(yaw_deg=90.0)  # ROS yaw 90° (facing north) is compass heading 0
    odom = [(k * 10**8, odometry(k * 10**8, 5.0, 5.0 + 0.01 * k, 1.0, q)) for k in range(12)]
    joints = [(k * 5 * 10**7, joint_state(k * 5 * 10**7, ["rl", "bl"], [0.01, -0.02], [0, 0])) for k in range(24)]
    bag = write_bag({"/rover/odom": odom, "/rover/joints": joints})
    r = admin.post(f"/api/plans/{pid}/drives", content=bag, headers={"Content-Type": "application/octet-stream"},
                   params={"odometry_topic": "/rover/odom", "joint_topic": "/rover/joints",
                           "joint_map": "rl=rocker_left_deg,bl=-bogie_left_deg", "name": "bagged"})
    assert r.status_code == 201, r.text
    assert r.json()["format"] == "rosbag2" and r.json()["samples"] == 12
    detail = admin.get(f"/api/plans/{pid}/drives/{r.json()['id']}").json()["columns"]
    assert detail["heading_deg"] == pytest.approx([0.0] * 12, abs=1e-9) and detail["y"][-1] == pytest.approx(5.11)
    np.testing.assert_allclose(detail["rocker_left_deg"], math.degrees(0.01))
    np.testing.assert_allclose(detail["bogie_left_deg"], math.degrees(0.02))
    assert [d["name"] for d in admin.get(f"/api/plans/{pid}/drives").json()] == ["day2", "bagged"]


def test_a_stored_drive_is_told_live_on_the_plan_and_a_deletion_too(server, admin, plan):
    pid = plan["id"]
    url = server.url.replace("http", "ws") + f"/api/plans/{pid}/events"
    with connect(url, additional_headers={"Authorization": f"Bearer {server.token}"}, open_timeout=10) as ws:
        r = admin.post(f"/api/plans/{pid}/drives", files={"file": ("d.csv", to_csv(from_columns(columns())))})
        assert r.status_code == 201, r.text
        event = json.loads(ws.recv(timeout=10))
        assert event["kind"] == "drive_added" and event["author"] == "admin"
        assert event["payload"]["drive"] == r.json() and event["revision"] == plan["revision"]
        assert admin.delete(f"/api/plans/{pid}/drives/{r.json()['id']}").json() == {"deleted": r.json()["id"]}
        event = json.loads(ws.recv(timeout=10))
        assert (event["kind"], event["payload"]["drive_id"]) == ("drive_deleted", r.json()["id"])
    assert admin.get(f"/api/plans/{pid}").json()["revision"] == plan["revision"]  # no edit: the revision stays
    # ...and the plan as it was at that revision was last changed by the change that made it, not by a drive
    made = [h for h in admin.get(f"/api/plans/{pid}/history").json()
            if h["revision"] == plan["revision"] and not h["kind"].startswith("drive_")]
    past = admin.get(f"/api/plans/{pid}/revisions/{plan['revision']}").json()["plan"]
    assert past["updated_at"] == made[0]["created_at"], (past["updated_at"], made)
    assert admin.get(f"/api/plans/{pid}/drives/{r.json()['id']}").status_code == 404
    kept = admin.post(f"/api/plans/{pid}/drives", files={"file": ("e.csv", to_csv(from_columns(columns())))})
    history = admin.get(f"/api/plans/{pid}/history").json()
    assert [h["kind"] for h in history[:3]] == ["drive_added", "drive_deleted", "drive_added"]
    # A plan with drives can be deleted: they go with it.
    r = admin.delete(f"/api/plans/{pid}", headers={"If-Match": f'"{plan["revision"]}"'})
    assert r.status_code == 200, r.text
    assert admin.get(f"/api/plans/{pid}/drives/{kept.json()['id']}").status_code == 404


def test_scientists_on_the_plan_import_and_viewers_read(server, admin, plan, users):
    pid = plan["id"]
    body = to_csv(from_columns(columns()))
    with as_client(server, users["viewer"]) as viewer:
        r = viewer.post(f"/api/plans/{pid}/drives", content=body, headers={"Content-Type": "text/csv"})
        assert r.status_code == 403, r.text
    for who in ("scientist", "member"):
        with as_client(server, users[who]) as c:
            r = c.post(f"/api/plans/{pid}/drives", content=body, headers={"Content-Type": "text/csv"})
            assert r.status_code == 201, (who, r.text)
            assert r.json()["created_by"] == f"drives-{who}"
    drive_id = r.json()["id"]
    with as_client(server, users["viewer"]) as viewer:
        assert len(viewer.get(f"/api/plans/{pid}/drives").json()) == 2
        assert viewer.get(f"/api/plans/{pid}/drives/{drive_id}").status_code == 200
        assert viewer.delete(f"/api/plans/{pid}/drives/{drive_id}").status_code == 403
    with server.client(None) as nobody:
        assert nobody.get(f"/api/plans/{pid}/drives").status_code == 401
        assert nobody.post(f"/api/plans/{pid}/drives", content=body, headers={"Content-Type": "text/csv"}) \
            .status_code == 401


GOOD = "t_s,x,y,heading_deg\n0,1,1,0\n0.1,1,1.01,0\n"


@pytest.mark.parametrize("case", ["bad cell", "decreasing time", "unknown column", "empty", "deep line",
                                  "not an object", "bag with one topic", "not a bag", "unknown field", "fields in two places",
                                  "unknown format", "no file"])
def test_a_bad_file_is_refused_naming_where_and_nothing_is_stored(server, admin, plan, case):
    pid = plan["id"]
    csv_post = {"content": None, "headers": {"Content-Type": "text/csv"}}
    expected_field, words = None, None
    if case == "bad cell":
        kwargs, expected_field = {**csv_post, "content": GOOD + "0.2,1,one,0\n"}, "line 4: y"
    elif case == "decreasing time":
        kwargs, expected_field = {**csv_post, "content": GOOD + "0.05,1,1.02,0\n"}, "line 4: t_s"
    elif case == "unknown column":
        kwargs, expected_field = {**csv_post, "content": "t_s,x,y,heading_deg,volts\n0,1,1,0,28\n"}, "line 1: volts"
    elif case == "empty":
        kwargs, expected_field = {**csv_post, "content": b""}, "file"
    elif case == "deep line":
        kwargs = {"files": {"file": ("d.jsonl", b"[" * 64 + b"]" * 64 + b"\n")}}
        expected_field, words = "line 1", "nested"
    elif case == "not an object":
        kwargs = {"content": b'{"t_s": 0, "x": 0, "y": 0, "heading_deg": 0}\n"hello"\n',
                  "headers": {"Content-Type": "application/x-ndjson"}}
        expected_field = "line 2"
    elif case == "bag with one topic":
        q = quaternion()
        bag = write_bag({"/odom": [(k * 10**8, odometry(k * 10**8, 1.0, 1.0 + k, 0.0, q)) for k in range(3)]})
        kwargs = {"files": {"file": ("d.db3", bag)}}
        expected_field, words = "joint_topic", "'/joint_states'"
    elif case == "not a bag":
        kwargs = {"content": b"\x00" * 100, "headers": {"Content-Type": "application/octet-stream"}}
        expected_field = "file"
    elif case == "unknown field":
        kwargs, expected_field = {**csv_post, "content": GOOD, "params": {"speed": "1"}}, "speed"
    elif case == "fields in two places":
        kwargs, expected_field = {"files": {"file": ("d.csv", GOOD.encode())}, "params": {"sol": "3"}}, "sol"
    elif case == "unknown format":
        kwargs, expected_field = {"content": GOOD, "headers": {"Content-Type": "text/plain"}}, "format"
    else:
        kwargs, expected_field = {"files": {"other": ("d.csv", GOOD.encode())}}, "file"
    before = admin.get(f"/api/plans/{pid}/drives").json()
    r = admin.post(f"/api/plans/{pid}/drives", **kwargs)
    assert r.status_code == 422, r.text
    error = r.json()["error"]
    assert error["field"] == expected_field, error
    if words:
        assert words in error["message"]
    assert admin.get(f"/api/plans/{pid}/drives").json() == before == []


def test_an_oversized_body_is_413_before_it_is_read(server, admin, plan):
    """Declared over the cap: refused on the headers alone, the body never sent."""
    from wits.telemetry import MAX_BYTES

    host, port = server.url.removeprefix("http://").split(":")
    with socket.create_connection((host, int(port)), timeout=10) as s:
        s.sendall((f"POST /api/plans/{plan['id']}/drives HTTP/1.1\r\nHost: x\r\n"
                   f"Authorization: Bearer {server.token}\r\nContent-Type: text/csv\r\n"
                   f"Content-Length: {MAX_BYTES + 2 * 2**20}\r\n\r\n").encode())
        answer = b""
        while b"\r\n\r\n" not in answer or not answer.rstrip().endswith(b"}"):
            chunk = s.recv(65536)
            if not chunk:
                break
            answer += chunk
    head, _, body = answer.partition(b"\r\n\r\n")
    assert head.startswith(b"HTTP/1.1 413"), answer[:300]
    assert json.loads(body)["error"]["code"] == "too_large"
    assert admin.get(f"/api/plans/{plan['id']}/drives").json() == []


@pytest.fixture(params=["sqlite", "postgresql"])
def sessions(request, tmp_path):
    """Sessions of a migrated database (the drives' own code, in this process)."""
    from wits.storage import make_engine, migrate, session_factory

    url = request.getfixturevalue("postgres").new_database() if request.param == "postgresql" \
        else f"sqlite:///{tmp_path / 'drives.db'}"
    migrate(url)
    engine = make_engine(url)
    yield session_factory(engine)
    engine.dispose()


def test_a_drive_of_the_revision_sent_makes_the_plan_executed_and_others_change_nothing(sessions):
    from types import SimpleNamespace

    from wits.drives import service
    from wits.plans import status
    from wits.storage import plans as store

    user = SimpleNamespace(username="cora")
    tel = from_columns(columns())
    with sessions() as db:
        terrain = store.add_terrain(db, name="t", kind="synthetic", params={}, info={}, status="ready")
        plan = store.add_plan(db, name="p", terrain_id=terrain.id, rover={"key": "m2020"}, settings={})
        record, events = service.store_drive(db, plan, tel, name="before", author="cora")
        assert (plan.status, record.plan_revision, [e.kind for e in events]) == ("draft", 1, ["drive_added"])
        status.approve(db, plan, 1, user)
        status.claim_send(db, plan, 1)
        assert plan.status == "sent"
        record, events = service.store_drive(db, plan, tel, name="executed", author="cora", source="rover")
        assert [e.kind for e in events] == ["drive_added", "plan_status"]
        assert plan.status == "executed" and plan.executed_at is not None and record.plan_revision == 1
        # Only drive and status events at revision 1 (this plan was made without its plan_created): none
        # of them answers "who made revision 1".
        assert store.event_at(db, plan.id, 1) is None
        db.commit()
    with sessions() as db:
        plan = store.get_plan(db, plan.id)
        assert [d.name for d in service.list_drives(db, plan)] == ["before", "executed"]
        drive, back = service.telemetry_of(db, plan, record.id)
        assert drive.source == "rover" and back.present() == tel.present()
        for name in tel.present():
            np.testing.assert_array_equal(back[name], tel[name])


def test_the_client_imports_lists_and_reads_columns_as_numpy(server, plan, tmp_path):
    import wits
    from wits.errors import ImportRowsError

    tel = from_columns(columns())
    path = tmp_path / "sol14.csv"
    path.write_text(to_csv(tel))
    with wits.Client(server.url, server.token) as c:
        drive = c.import_drive(plan["id"], path, sol=14, source="rover")
        assert (drive.name, drive.sol, drive.format) == ("sol14", 14, "csv")
        assert [d.id for d in c.drives(plan["id"])] == [drive.id]
        got = c.drive(plan["id"], drive.id)
        assert got.drive == drive and got.table.num_rows == 40
        for name in tel.present():
            np.testing.assert_array_equal(got[name], tel[name], err_msg=name)
        assert np.isnan(got["roll_deg"]).all()
        bag = write_bag({"/odom": [(k * 10**8, odometry(k * 10**8, 1.0, 1.0 + k, 0.0, quaternion())) for k in range(3)]})
        assert c.import_drive(plan["id"], bag, format="rosbag2", joint_topic="").samples == 3
        with pytest.raises(ImportRowsError) as err:
            c.import_drive(plan["id"], b"t_s,x,y,heading_deg\n0,0,0,0\n1,x,0,0\n", filename="bad.csv")
        assert err.value.field == "line 3: x" and err.value.rows[0]["line"] == 3
        assert c.delete_drive(plan["id"], drive.id).deleted == drive.id
        assert len(c.drives(plan["id"])) == 1


def test_wits_drive_import_and_list(server, plan, tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    from cli_run import run_wits

    path = tmp_path / "drive.jsonl"
    path.write_text(to_jsonl(from_columns(columns())))
    env = {"WITS_URL": server.url, "WITS_TOKEN": server.token}
    wits_bin = Path(sys.executable).with_name("wits")
    done = subprocess.run([str(wits_bin), "drive", "import", str(plan["id"]), str(path), "--name", "cli drive",
                           "--sol", "15"], capture_output=True, text=True, env={**__import__("os").environ, **env},
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert "40 samples" in done.stdout and "'cli drive'" in done.stdout
    listed = run_wits("drive", "list", str(plan["id"]), "--json", **env)
    assert listed.returncode == 0 and [(d["name"], d["sol"]) for d in json.loads(listed.stdout)] == [("cli drive", 15)]
    table = run_wits("drive", "list", str(plan["id"]), **env)
    assert "cli drive" in table.stdout.splitlines()[1]
    bad = tmp_path / "bad.csv"
    bad.write_text("t_s,x,y,heading_deg\n0,0,0,0\n1,0,nan,0\n")
    refused = run_wits("drive", "import", str(plan["id"]), str(bad), **env)
    assert refused.returncode == 3 and "line 3 (y)" in refused.stderr, refused.stderr
    missing = run_wits("drive", "import", str(plan["id"]), str(bad), "--joint-map", "a=b", **env)
    assert missing.returncode == 3 and "joint_map" in missing.stderr
