"""Object versions (docs/design.md §8.1): a write based on ``If-Match: "v<N>"`` is refused only when the
object it changes changed after N; the bare plan revision keeps the whole-plan rule for older clients.
On the worker's shared servers, SQLite and PostgreSQL."""
import pytest

import wits
from wits.errors import ConflictError, EditConflict
from server import shared_plan_fixtures


server, admin, terrain = shared_plan_fixtures("versions.terrain", 9)


@pytest.fixture
def plan(admin, terrain, request):
    return admin.post("/api/plans", json={"name": f"versions.{request.node.name}", "terrain_id": terrain["id"]}).json()


def tag(version):
    return {"If-Match": f'"v{version}"'}


def add(admin, pid, x, comment=""):
    r = admin.post(f"/api/plans/{pid}/hazards", json={"x": x, "y": 10, "radius": 1, "comment": comment})
    assert r.status_code == 201, r.text
    return r.json()["hazard"]


def test_edits_to_different_objects_based_on_old_versions_all_succeed(admin, plan):
    pid = plan["id"]
    a, b = add(admin, pid, 10, "a"), add(admin, pid, 20, "b")
    seen = admin.get(f"/api/plans/{pid}/state").json()  # what a user opened; everyone else then writes
    wp = admin.put(f"/api/plans/{pid}/waypoints", json={"waypoints": [{"x": 5, "y": 5}, {"x": 30, "y": 30}]},
                   headers=tag(seen["plan"]["waypoints_version"]))
    assert wp.status_code == 200, wp.text
    moved_a = admin.put(f"/api/plans/{pid}/hazards/{a['id']}", json={"x": 11, "y": 10, "radius": 1},
                        headers=tag(a["version"]))
    assert moved_a.status_code == 200, moved_a.text
    settings = {**seen["plan"]["settings"], "step": 0.2}
    patched = admin.patch(f"/api/plans/{pid}", json={"settings": settings}, headers=tag(seen["plan"]["settings_version"]))
    assert patched.status_code == 200, patched.text
    renamed = admin.patch(f"/api/plans/{pid}", json={"name": plan["name"] + ".renamed"}, headers=tag(seen["revision"]))
    assert renamed.status_code == 200, renamed.text
    # B's edit is based on the state before all of that: it touched none of it.
    moved_b = admin.put(f"/api/plans/{pid}/hazards/{b['id']}", json={"x": 21, "y": 10, "radius": 3},
                        headers=tag(seen["revision"]))
    assert moved_b.status_code == 200, moved_b.text
    now = admin.get(f"/api/plans/{pid}/state").json()
    assert now["revision"] == seen["revision"] + 5
    assert [(h["x"], h["radius"]) for h in now["hazards"]] == [(11, 1), (21, 3)]
    assert now["waypoints"] == [{"x": 5, "y": 5}, {"x": 30, "y": 30}] and now["plan"]["settings"]["step"] == 0.2
    versions = now["plan"]
    assert (versions["waypoints_version"], versions["settings_version"], versions["version"]) == \
        (seen["revision"] + 1, seen["revision"] + 3, seen["revision"] + 4)
    assert [h["version"] for h in now["hazards"]] == [seen["revision"] + 2, seen["revision"] + 5]


def test_an_edit_of_an_object_changed_since_is_refused_with_the_object_as_it_is(admin, plan):
    pid = plan["id"]
    h = add(admin, pid, 10, "rock")
    theirs = admin.put(f"/api/plans/{pid}/hazards/{h['id']}", json={"x": 12, "y": 10, "radius": 2, "comment": "theirs"},
                       headers=tag(h["version"])).json()
    revision = theirs["revision"]
    mine = admin.put(f"/api/plans/{pid}/hazards/{h['id']}", json={"x": 14, "y": 10, "radius": 1, "comment": "mine"},
                     headers=tag(h["version"]))
    assert mine.status_code == 409, mine.text
    error = mine.json()["error"]
    assert error["code"] == "edit_conflict" and error["object"] == "hazard" and error["field"] == "If-Match"
    assert error["current"] == theirs["hazard"] and error["current_version"] == revision
    assert error["current_revision"] == revision and error["changed_by"] == "admin" and error["changed_at"]
    assert admin.get(f"/api/plans/{pid}").json()["revision"] == revision  # the refused write left no gap
    # Keeping mine is the same write based on the version now shown.
    kept = admin.put(f"/api/plans/{pid}/hazards/{h['id']}", json={"x": 14, "y": 10, "radius": 1, "comment": "mine"},
                     headers=tag(error["current_version"]))
    assert kept.status_code == 200 and kept.json()["hazard"]["comment"] == "mine"
    gone = admin.delete(f"/api/plans/{pid}/hazards/{h['id']}", headers=tag(h["version"]))
    assert gone.status_code == 409 and gone.json()["error"]["current"]["comment"] == "mine"


@pytest.mark.parametrize("what", ["waypoints", "settings", "plan"])
def test_each_plan_part_conflicts_only_with_itself(admin, plan, what):
    pid, base = plan["id"], plan["revision"]
    wp = {"waypoints": [{"x": 5, "y": 5}, {"x": 9, "y": 9}]}
    writes = {"waypoints": lambda v: admin.put(f"/api/plans/{pid}/waypoints", json=wp, headers=tag(v)),
              "settings": lambda v: admin.patch(f"/api/plans/{pid}", json={"settings": {**plan["settings"], "step": 0.3}},
                                                headers=tag(v)),
              "plan": lambda v: admin.patch(f"/api/plans/{pid}", json={"rover": "m2020"}, headers=tag(v))}
    assert writes[what](base).status_code == 200
    for other, write in writes.items():
        answer = write(base)
        if other == what:
            assert answer.status_code == 409 and answer.json()["error"]["object"] == what, answer.text
        else:
            assert answer.status_code == 200, (other, answer.text)


def test_the_bare_plan_revision_keeps_the_whole_plan_rule(admin, plan):
    pid, rev = plan["id"], plan["revision"]
    h = add(admin, pid, 10)  # someone adds a hazard: revision + 1
    old = admin.put(f"/api/plans/{pid}/waypoints", json={"waypoints": []}, headers={"If-Match": f'"{rev}"'})
    assert old.status_code == 409 and old.json()["error"]["code"] == "stale_revision"
    in_body = admin.put(f"/api/plans/{pid}/waypoints", json={"waypoints": [], "revision": rev})
    assert in_body.status_code == 409 and in_body.json()["error"]["current_revision"] == rev + 1
    current = admin.put(f"/api/plans/{pid}/hazards/{h['id']}", json={"x": 10, "y": 10, "radius": 4, "revision": rev + 1})
    assert current.status_code == 200, current.text


def test_a_version_newer_than_the_plan_or_malformed_is_refused(admin, plan):
    pid = plan["id"]
    future = admin.put(f"/api/plans/{pid}/waypoints", json={"waypoints": []}, headers=tag(plan["revision"] + 5))
    assert future.status_code == 409 and future.json()["error"]["code"] == "stale_revision"
    for bad in ('"x3"', '"v"', '"v-1"', 'v"3"'):
        r = admin.put(f"/api/plans/{pid}/waypoints", json={"waypoints": []}, headers={"If-Match": bad})
        assert r.status_code == 422 and r.json()["error"]["field"] == "If-Match", bad
    missing = admin.delete(f"/api/plans/{pid}/hazards/{add(admin, pid, 10)['id']}")
    assert missing.status_code == 428
    deleted = admin.delete(f"/api/plans/{pid}", headers=tag(plan["revision"]))  # the hazard came after
    assert deleted.status_code == 409 and deleted.json()["error"]["object"] == "plan"


def test_the_client_names_versions_and_raises_the_conflict_with_the_current_object(server, plan):
    with wits.Client(server.url, server.token) as c:
        pid = plan["id"]
        h = c.add_hazard(pid, 10, 10, 1, comment="first").hazard
        c.update_hazard(pid, h.id, version=h.version, comment="theirs")
        with pytest.raises(EditConflict) as caught:
            c.update_hazard(pid, h.id, version=h.version, comment="mine")
        assert isinstance(caught.value, ConflictError) and caught.value.what == "hazard"
        assert caught.value.current["comment"] == "theirs" and caught.value.changed_by == "admin"
        wp = c.waypoints(pid)
        c.set_waypoints(pid, [(5, 5), (9, 9)], version=wp.version)  # the hazard edits do not refuse it
        with pytest.raises(EditConflict):
            c.set_waypoints(pid, [(5, 5)], version=wp.version)
        state = c.plan_state(pid)
        assert state.waypoints.version == state.plan.waypoints_version == state.revision
        assert c.delete_hazard(pid, h.id, version=state.hazards[0].version) == state.revision + 1
