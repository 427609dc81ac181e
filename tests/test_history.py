"""A plan's history (docs/design.md §8.1 "History"): the change list from the event log, any past revision
rebuilt by replaying it (equal to the state read when that revision was current), and restoring one as a
new revision. On the worker's shared servers, SQLite and PostgreSQL."""
import pytest

from server import shared_plan_fixtures


server, admin, terrain = shared_plan_fixtures("history.terrain", 4)


def comparable(state):
    """A state without what a replay cannot know to the microsecond (the plan's updated_at)."""
    plan = {k: v for k, v in state["plan"].items() if k != "updated_at"}
    return {**state, "plan": plan}


@pytest.fixture(scope="module")
def story(admin, terrain):
    """A plan taken through every kind of change; the state read at each revision."""
    plan = admin.post("/api/plans", json={"name": "history.plan", "terrain_id": terrain["id"]}).json()
    pid = plan["id"]
    states = {1: admin.get(f"/api/plans/{pid}/state").json()}

    def tag():
        return {"If-Match": f'"{admin.get(f"/api/plans/{pid}").json()["revision"]}"'}

    def keep():
        state = admin.get(f"/api/plans/{pid}/state").json()
        states[state["revision"]] = state

    a = admin.post(f"/api/plans/{pid}/hazards", json={"x": 10, "y": 10, "radius": 1, "comment": "a"}).json()["hazard"]
    keep()
    admin.post(f"/api/plans/{pid}/hazards", json={"x": 20, "y": 12, "radius": 2, "comment": "b"}).raise_for_status()
    keep()
    admin.put(f"/api/plans/{pid}/waypoints", json={"waypoints": [{"x": 5, "y": 20}, {"x": 35, "y": 20}]},
              headers=tag()).raise_for_status()
    keep()
    csv = b"x,y,radius,comment\n30,30,1,imported one\n32,8,0.5,imported two\n"
    admin.post(f"/api/plans/{pid}/hazards/import", files={"file": ("h.csv", csv)}).raise_for_status()
    keep()
    admin.put(f"/api/plans/{pid}/hazards/{a['id']}", json={"x": 11, "y": 10, "radius": 3, "comment": "a, bigger"},
              headers=tag()).raise_for_status()
    keep()
    settings = {**plan["settings"], "step": 0.2}
    admin.patch(f"/api/plans/{pid}", json={"settings": settings, "name": "history.plan renamed"},
                headers=tag()).raise_for_status()
    keep()
    admin.delete(f"/api/plans/{pid}/hazards/{a['id']}", headers=tag()).raise_for_status()
    keep()
    return pid, states


def test_the_history_lists_every_change_newest_first(admin, story):
    pid, states = story
    entries = admin.get(f"/api/plans/{pid}/history").json()
    assert [e["revision"] for e in entries] == sorted(states, reverse=True)
    assert [e["summary"] for e in entries] == [
        f"deleted hazard {states[2]['hazards'][0]['id']}", "changed the name, settings",
        "changed hazard {} “a, bigger”".format(states[2]["hazards"][0]["id"]), "imported 2 hazards",
        "set 2 waypoints", "added hazard {} “b”".format(states[3]["hazards"][1]["id"]),
        "added hazard {} “a”".format(states[2]["hazards"][0]["id"]), "created the plan"]
    assert {e["author"] for e in entries} == {"admin"}
    older = admin.get(f"/api/plans/{pid}/history", params={"before": 4, "limit": 2}).json()
    assert [e["revision"] for e in older] == [3, 2]


def test_every_past_revision_is_the_state_read_when_it_was_current(admin, story):
    pid, states = story
    for revision, then in states.items():
        r = admin.get(f"/api/plans/{pid}/revisions/{revision}")
        assert r.status_code == 200, r.text
        assert comparable(r.json()) == comparable(then), revision
    for missing in (0, max(states) + 1):
        r = admin.get(f"/api/plans/{pid}/revisions/{missing}")
        assert r.status_code in (404, 422) and r.json()["error"]["field"] in ("revision", None), r.text


def test_restoring_a_revision_makes_it_the_next_one(admin, story, server):
    pid, states = story
    current = admin.get(f"/api/plans/{pid}").json()["revision"]
    stale = admin.post(f"/api/plans/{pid}/restore", json={"from_revision": 4}, headers={"If-Match": f'"{current - 1}"'})
    assert stale.status_code == 409, stale.text
    assert admin.post(f"/api/plans/{pid}/restore", json={"from_revision": 4}).status_code == 428
    r = admin.post(f"/api/plans/{pid}/restore", json={"from_revision": 4}, headers={"If-Match": f'"v{current}"'})
    assert r.status_code == 200 and r.json()["revision"] == current + 1, r.text
    now, then = admin.get(f"/api/plans/{pid}/state").json(), states[4]
    fields = ("x", "y", "z", "radius", "comment", "source")
    def shown(hazards):  # a hazard deleted since comes back with a new id, so last in id order
        return sorted(({k: h[k] for k in fields} for h in hazards), key=lambda h: h["comment"])
    assert shown(now["hazards"]) == shown(then["hazards"])
    both = {h["id"] for h in states[current]["hazards"]} & {h["id"] for h in then["hazards"]}
    assert both and both <= {h["id"] for h in now["hazards"]}  # hazards still there keep their ids
    assert len(now["hazards"]) == len(then["hazards"])  # the ones added since are gone
    assert now["waypoints"] == then["waypoints"] and now["plan"]["settings"] == then["plan"]["settings"]
    assert now["plan"]["name"] == "history.plan"
    assert admin.get(f"/api/plans/{pid}/history").json()[0]["summary"] == "restored revision 4"
    # The restore is in the log like any change: its revision replays to the state it made.
    assert comparable(admin.get(f"/api/plans/{pid}/revisions/{current + 1}").json()) == comparable(now)
    with server.client(token=None) as anonymous:
        assert anonymous.get(f"/api/plans/{pid}/history").status_code == 401


def test_a_plan_made_from_a_plan_file_replays_to_what_it_holds(admin, story):
    pid, _ = story
    document = admin.get(f"/api/plans/{pid}/export/plan.json").content
    made = admin.post("/api/plans/import", content=document, headers={"Content-Type": "application/json"})
    assert made.status_code == 201, made.text
    new = made.json()["id"]
    state = admin.get(f"/api/plans/{new}/state").json()
    assert state["hazards"] and state["waypoints"]  # the file's, at revision 1
    assert comparable(admin.get(f"/api/plans/{new}/revisions/1").json()) == comparable(state)
