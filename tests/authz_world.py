"""The fixture set of the authorization matrix: a terrain, two plans, a user of every kind, and fresh
things to delete, all made through the API by the admin."""
from __future__ import annotations

import itertools

import httpx

from server import Server
from utm_dem import write_utm_dem

PASSWORD = "a long matrix password"
# Who asks: nobody; a user of each global role; a global viewer who is a planner on plan B only
# ("a member of another plan"); a global viewer who is a scientist on plan A (the plan asked about).
COLUMNS = ("none", "viewer", "scientist", "planner", "admin", "outsider", "member")
GLOBAL_ROLE = {"viewer": "viewer", "scientist": "scientist", "planner": "planner", "outsider": "viewer",
               "member": "viewer", "bystander": "viewer", "loginuser": "viewer"}
PATH = [(5.0, 5.0), (20.0, 20.0)]


class World:
    def __init__(self, server: Server, tmp_path):
        self.server = server
        self.admin = server.client()
        self._names = itertools.count(1)
        self.tokens = {"admin": server.token}
        for name, role in GLOBAL_ROLE.items():
            self._ok(self.admin.post("/api/users", json={"username": name, "password": PASSWORD, "role": role}))
            if name in COLUMNS:
                self.tokens[name] = self._ok(self.admin.post(f"/api/users/{name}/tokens", json={}))["token"]
        self.terrain = self._ok(self.admin.post("/api/terrains/synthetic", json={
            "name": "matrix", "seed": 3, "size_m": 40, "cell_size": 0.2}))["id"]
        self.plan = self.new_plan("plan A")
        self.other_plan = self.new_plan("plan B", member=False)
        self._ok(self.admin.put(f"/api/plans/{self.other_plan}/members/outsider", json={"role": "planner"}))
        self.hazard = self._ok(self.admin.post(f"/api/plans/{self.plan}/hazards",
                                               json={"x": 30, "y": 30, "radius": 1, "comment": "kept"}))["hazard"]["id"]
        self._ok(self.admin.put(f"/api/plans/{self.plan}/waypoints", json={
            "waypoints": [{"x": x, "y": y} for x, y in PATH], "revision": self.revision(self.plan)}))
        self.plan_file = self.admin.get(f"/api/plans/{self.plan}/export/plan.json").content
        self.dem = open(write_utm_dem(tmp_path / "upload.tif"), "rb").read()

    @staticmethod
    def _ok(response: httpx.Response):
        assert response.status_code < 300, response.text
        return response.json()

    def client(self, who: str) -> httpx.Client:
        return self.server.client(None if who == "none" else self.tokens[who])

    def unique(self, prefix: str) -> str:
        return f"{prefix}{next(self._names)}"

    def revision(self, plan_id: int) -> int:
        return self._ok(self.admin.get(f"/api/plans/{plan_id}"))["revision"]

    def new_plan(self, name: str, member: bool = True) -> int:
        """A plan on the matrix terrain, on which ``member`` is a scientist (as on plan A, not on B)."""
        plan = self._ok(self.admin.post("/api/plans", json={"name": name, "terrain_id": self.terrain}))["id"]
        if member:
            self._ok(self.admin.put(f"/api/plans/{plan}/members/member", json={"role": "scientist"}))
        return plan

    def new_hazard(self) -> tuple[int, int]:
        """A hazard on plan A to delete: (its id, the plan's revision after it)."""
        r = self._ok(self.admin.post(f"/api/plans/{self.plan}/hazards", json={"x": 35, "y": 5, "radius": 0.5}))
        return r["hazard"]["id"], r["revision"]

    def token_of(self, who: str) -> int:
        """The id of a new token of ``who``'s own (to revoke), found by listing with that token."""
        name = self.unique("revocable")
        username = "admin" if who == "admin" else who
        secret = self._ok(self.admin.post(f"/api/users/{username}/tokens", json={"name": name}))["token"]
        with self.server.client(secret) as own:
            return next(t["id"] for t in self._ok(own.get("/api/me/tokens")) if t["name"] == name)

    def close(self):
        self.admin.close()
