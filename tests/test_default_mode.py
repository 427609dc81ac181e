"""The exact pose solver is the default everywhere a mode can be left out (docs/engine.md "Small angle
against exact"): the library, route repair, the plan settings of a new plan, the stateless API, the
Python client; the CLI's default is tested in test_cli_simulate.py. A result says which solver made it."""
import inspect

import numpy as np

import wits
from server import shared_plan_fixtures
from wits.traverse.settings import PlanSettings

TILTED = wits.Terrain.from_array(np.add.outer(np.zeros(200), 0.25 * np.arange(200) * 0.1), cell_size=0.1)

server, admin, terrain = shared_plan_fixtures("default-mode.terrain", 11)


def test_the_library_defaults_to_exact_and_says_so():
    r = wits.simulate(TILTED, "m2020", [(5, 10), (15, 10)], step=0.5)
    assert r.summary["mode"] == "exact"
    exact = wits.simulate(TILTED, "m2020", [(5, 10), (15, 10)], step=0.5, mode="exact")
    assert np.array_equal(r.samples.pitch_deg, exact.samples.pitch_deg)
    small = wits.simulate(TILTED, "m2020", [(5, 10), (15, 10)], step=0.5, mode="small_angle")
    assert small.summary["mode"] == "small_angle"
    poses = wits.solve_poses(TILTED, wits.rovers.get("m2020"), 10.0, 10.0, 90.0)
    assert np.array_equal(poses.pitch_deg, wits.solve_poses(TILTED, wits.rovers.get("m2020"), 10.0, 10.0, 90.0,
                                                             mode="exact").pitch_deg)
    for function in (wits.simulate, wits.repair_route, wits.solve_poses, wits.Client.simulate):
        assert inspect.signature(function).parameters["mode"].default == "exact", function
    assert PlanSettings().mode == "exact"
    fix = wits.repair_route(TILTED, "m2020", [(5, 10), (15, 10)], step=0.5)
    assert fix.ok and fix.result.summary["mode"] == "exact"


def test_new_plans_and_the_api_default_to_exact_and_stored_plans_keep_theirs(admin, terrain):
    plan = admin.post("/api/plans", json={"name": "default-mode.new", "terrain_id": terrain["id"]}).json()
    assert plan["settings"]["mode"] == "exact"
    kept = admin.post("/api/plans", json={"name": "default-mode.small", "terrain_id": terrain["id"],
                                          "settings": {"mode": "small_angle"}}).json()
    for p in (plan, kept):
        admin.put(f"/api/plans/{p['id']}/waypoints", headers={"If-Match": f'"v{p["waypoints_version"]}"'},
                  json={"waypoints": [{"x": 10, "y": 10}, {"x": 30, "y": 12}]}).raise_for_status()
    assert admin.get(f"/api/plans/{plan['id']}/simulation").json()["summary"]["mode"] == "exact"
    assert admin.get(f"/api/plans/{kept['id']}/simulation").json()["summary"]["mode"] == "small_angle"
    r = admin.post("/api/simulate", json={"terrain_id": terrain["id"], "waypoints": [{"x": 10, "y": 10},
                                                                                    {"x": 30, "y": 12}]})
    assert r.status_code == 200 and r.json()["summary"]["mode"] == "exact", r.text
