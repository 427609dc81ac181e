"""A hypothesis state machine of 2–4 clients editing one plan through real servers, each from what it last
read (docs/design.md §8.1 "Revisions and versions"), for tests/test_no_lost_updates.py.

The model is the plan as the acknowledged writes leave it: each hazard, the waypoints and the settings
with their versions. Every write names the version its client last saw of the object it changes; the
server must acknowledge it exactly when the model says that object has not changed since, and refuse
it (409 ``edit_conflict``, carrying the object as the model has it) exactly when it has. Reads compare
the whole stored plan with the model; at the end the event log, replayed alone, gives the same plan.
"""
from __future__ import annotations

import hypothesis.strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, precondition, rule

from plan_writes import new_plan

FIELDS = ("x", "y", "radius", "comment")


def shown(hazard: dict) -> dict:
    return {k: hazard[k] for k in FIELDS}


class PlanEditors(RuleBasedStateMachine):
    servers: list = []  # set by the test: one or two processes on one database
    events_since = None  # the test module's event-log reader

    def __init__(self):
        super().__init__()
        self.http = [s.client() for s in self.servers]
        self.hazards: dict[int, dict] = {}   # id -> {"body", "version"}
        self.waypoints, self.waypoints_version = [], 1
        self.settings, self.settings_version = None, 1
        self.acknowledged = 0
        self.views: list[dict] = []          # per client: the versions it last saw

    def client(self, k: int):
        return self.http[k % len(self.http)]

    @initialize(clients=st.integers(2, 4))
    def open_plan(self, clients):
        self.plan_id, (x0, y0, x1, y1) = new_plan(self.http[0], "version model")
        self.box = (x0 + 5, y0 + 5, x1 - 5, y1 - 5)
        plan = self.http[0].get(f"/api/plans/{self.plan_id}").json()
        self.settings, self.revision = plan["settings"], plan["revision"]
        self.views = [{"hazards": {}, "waypoints": 1, "settings": 1} for _ in range(clients)]

    def point(self, u: float, v: float) -> dict:
        x0, y0, x1, y1 = self.box
        return {"x": round(x0 + u * (x1 - x0), 3), "y": round(y0 + v * (y1 - y0), 3)}

    # -- reads -----------------------------------------------------------------------------------
    @rule(k=st.integers(0, 3))
    def read(self, k):
        view = self.views[k % len(self.views)]
        state = self.client(k).get(f"/api/plans/{self.plan_id}/state").json()
        assert state["revision"] == self.revision
        assert {h["id"]: shown(h) for h in state["hazards"]} == {i: h["body"] for i, h in self.hazards.items()}
        assert {h["id"]: h["version"] for h in state["hazards"]} == {i: h["version"] for i, h in self.hazards.items()}
        assert state["waypoints"] == self.waypoints and state["plan"]["waypoints_version"] == self.waypoints_version
        assert state["plan"]["settings"] == self.settings and state["plan"]["settings_version"] == self.settings_version
        view["hazards"] = {h["id"]: h["version"] for h in state["hazards"]}
        view["waypoints"], view["settings"] = self.waypoints_version, self.settings_version

    # -- writes ----------------------------------------------------------------------------------
    def expect(self, r, changed: bool, current):
        """A write is refused exactly when its object changed since the version it named."""
        if changed:
            assert r.status_code == 409, r.text
            error = r.json()["error"]
            assert error["code"] == "edit_conflict" and error["current_revision"] == self.revision, error
            assert error["current"] == current(error["current"]), error
            return error["current_version"]
        assert r.status_code in (200, 201), r.text
        assert r.json()["revision"] == self.revision + 1
        self.revision += 1
        self.acknowledged += 1
        return None

    @rule(k=st.integers(0, 3), u=st.floats(0, 1), v=st.floats(0, 1), radius=st.sampled_from([0.5, 1.25, 3.0]))
    def add_hazard(self, k, u, v, radius):
        body = {**self.point(u, v), "radius": radius, "comment": f"client {k}"}
        r = self.client(k).post(f"/api/plans/{self.plan_id}/hazards", json=body)  # no version: a creation
        self.expect(r, False, None)
        hazard = r.json()["hazard"]
        self.hazards[hazard["id"]] = {"body": body, "version": hazard["version"]}
        self.views[k % len(self.views)]["hazards"][hazard["id"]] = hazard["version"]

    def seen_hazard(self, k, pick):
        known = sorted(i for i in self.views[k % len(self.views)]["hazards"] if i in self.hazards)
        return known[pick % len(known)] if known else None

    @precondition(lambda self: self.hazards)
    @rule(k=st.integers(0, 3), pick=st.integers(0, 20), u=st.floats(0, 1), comment=st.text("abc ", max_size=5))
    def edit_hazard(self, k, pick, u, comment):
        hid = self.seen_hazard(k, pick)
        if hid is None:
            return
        view = self.views[k % len(self.views)]["hazards"]
        body = {**self.point(u, 0.5), "radius": 1.0, "comment": comment}
        r = self.client(k).put(f"/api/plans/{self.plan_id}/hazards/{hid}", json=body,
                               headers={"If-Match": f'"v{view[hid]}"'})
        model = self.hazards[hid]
        refused = self.expect(r, model["version"] > view[hid],
                              lambda now: {**now, **model["body"], "version": model["version"]})
        if refused is None:
            model.update(body=body, version=r.json()["hazard"]["version"])
        view[hid] = model["version"]

    @precondition(lambda self: self.hazards)
    @rule(k=st.integers(0, 3), pick=st.integers(0, 20))
    def delete_hazard(self, k, pick):
        hid = self.seen_hazard(k, pick)
        if hid is None:
            return
        view = self.views[k % len(self.views)]["hazards"]
        model = self.hazards[hid]
        r = self.client(k).delete(f"/api/plans/{self.plan_id}/hazards/{hid}", headers={"If-Match": f'"v{view[hid]}"'})
        refused = self.expect(r, model["version"] > view[hid],
                              lambda now: {**now, **model["body"], "version": model["version"]})
        if refused is None:
            del self.hazards[hid]
            del view[hid]
        else:
            view[hid] = model["version"]

    @rule(k=st.integers(0, 3), u=st.floats(0, 1), v=st.floats(0, 1))
    def set_waypoints(self, k, u, v):
        view = self.views[k % len(self.views)]
        route = [self.point(u, v), self.point(1 - u, 1 - v)]
        r = self.client(k).put(f"/api/plans/{self.plan_id}/waypoints", json={"waypoints": route},
                               headers={"If-Match": f'"v{view["waypoints"]}"'})
        refused = self.expect(r, self.waypoints_version > view["waypoints"],
                              lambda _: {"waypoints": self.waypoints, "version": self.waypoints_version})
        if refused is None:
            self.waypoints, self.waypoints_version = route, self.revision
        view["waypoints"] = self.waypoints_version

    @rule(k=st.integers(0, 3), step=st.sampled_from([0.05, 0.1, 0.2]))
    def change_settings(self, k, step):
        view = self.views[k % len(self.views)]
        settings = {**self.settings, "step": step}
        r = self.client(k).patch(f"/api/plans/{self.plan_id}", json={"settings": settings},
                                 headers={"If-Match": f'"v{view["settings"]}"'})
        refused = self.expect(r, self.settings_version > view["settings"],
                              lambda now: {**now, "settings": self.settings, "settings_version": self.settings_version})
        if refused is None:
            self.settings, self.settings_version = settings, self.revision
        view["settings"] = self.settings_version

    @invariant()
    def revision_counts_the_acknowledged_writes(self):
        if self.views:
            assert self.revision == 1 + self.acknowledged

    def teardown(self):
        try:
            if self.views:
                self.log_replays_to_the_plan()
        finally:
            for c in self.http:
                c.close()

    def log_replays_to_the_plan(self):
        events = type(self).events_since(self.servers[-1], self.plan_id, 0, 1 + self.acknowledged)
        hazards, waypoints, settings = {}, [], None
        for e in events:
            payload = e["payload"]
            if e["kind"] == "plan_created":
                settings = payload["plan"]["settings"]
            elif e["kind"] in ("hazard_added", "hazard_updated"):
                hazards[payload["hazard"]["id"]] = shown(payload["hazard"])
            elif e["kind"] == "hazard_deleted":
                del hazards[payload["hazard_id"]]
            elif e["kind"] == "waypoints_set":
                waypoints = payload["waypoints"]
            elif e["kind"] == "plan_updated":
                settings = payload.get("settings", settings)
        assert [e["revision"] for e in events] == list(range(1, self.revision + 1))
        assert hazards == {i: h["body"] for i, h in self.hazards.items()}
        assert waypoints == self.waypoints and settings == self.settings
