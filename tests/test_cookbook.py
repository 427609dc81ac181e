"""The scripting cookbook (docs/scripting.md, "Cookbook"): each script exactly as printed there, run as a
real process against a real server, answers with the exit codes the page promises."""
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from server import free_port, shared_server, upload_ready

PAGE = Path(__file__).resolve().parents[1] / "docs" / "scripting.md"
SCRIPTS = dict(re.findall(r"```python\n# cookbook: (\S+).*?\n(.*?)```", PAGE.read_text(), flags=re.S))


@pytest.fixture(scope="module")
def server(request):
    return shared_server(request)


@pytest.fixture(scope="module")
def scripts(tmp_path_factory):
    assert set(SCRIPTS) == {"drive_check.py", "batch_routes.py", "watch_plan.py"}, sorted(SCRIPTS)
    folder = tmp_path_factory.mktemp("cookbook")
    for name, text in SCRIPTS.items():
        (folder / name).write_text(text)
    return folder


@pytest.fixture(scope="module")
def flat(server, tmp_path_factory):
    """A flat 40 m square (0.2 m cells) uploaded as a GeoTIFF: nothing but the hazards decides a class."""
    import rasterio
    from rasterio.transform import from_origin

    path = tmp_path_factory.mktemp("cookbook-dem") / "flat.tif"
    with rasterio.open(path, "w", driver="GTiff", width=200, height=200, count=1, dtype="float32",
                       transform=from_origin(0, 40, 0.2, 0.2)) as f:
        f.write(np.zeros((200, 200), np.float32), 1)
    with server.client() as c:
        terrain = upload_ready(c, "cookbook flat", {"dem": path})
    return terrain


def plan_with(server, terrain, name, waypoints, hazards=(), **settings) -> int:
    with server.client() as c:
        plan = c.post("/api/plans", json={"name": name, "terrain_id": terrain["id"],
                                          **({"settings": settings} if settings else {})}).json()
        for x, y, r in hazards:
            assert c.post(f"/api/plans/{plan['id']}/hazards", json={"x": x, "y": y, "radius": r}).status_code == 201
        revision = c.get(f"/api/plans/{plan['id']}").json()["revision"]
        r = c.put(f"/api/plans/{plan['id']}/waypoints", json={"revision": revision,
                                                             "waypoints": [{"x": x, "y": y} for x, y in waypoints]})
        assert r.status_code == 200, r.text
        return plan["id"]


def run(scripts, server, name, *args, url=None, token=None, **kwargs):
    env = {"WITS_URL": url or server.url, "WITS_TOKEN": token or server.token, "PATH": "/usr/bin:/bin"}
    return subprocess.run([sys.executable, str(scripts / name), *map(str, args)], capture_output=True, text=True,
                          timeout=120, env=env, **kwargs)


def test_drive_check_answers_safe_risky_collision_refused_and_unreachable(server, scripts, flat):
    route = [(5, 20), (35, 20)]
    safe = plan_with(server, flat, "cookbook safe", route, [(20, 35, 1.0)])
    risky = plan_with(server, flat, "cookbook risky", route, [(20, 35, 1.0)], safe_distance=50.0)
    blocked = plan_with(server, flat, "cookbook blocked", route, [(20, 20, 1.0)])
    done = run(scripts, server, "drive_check.py", safe)
    assert done.returncode == 0 and "-> exit 0" in done.stdout, done.stdout + done.stderr
    done = run(scripts, server, "drive_check.py", risky)
    assert done.returncode == 1 and " risky" in done.stdout, done.stdout + done.stderr
    done = run(scripts, server, "drive_check.py", blocked)
    assert done.returncode == 2 and " collision" in done.stdout, done.stdout + done.stderr
    for args, kwargs in (((999_999,), {}), ((safe,), {"token": "not-a-token"}), (("one",), {})):
        refused = run(scripts, server, "drive_check.py", *args, **kwargs)
        assert refused.returncode == 3 and "refused" in refused.stderr and "Traceback" not in refused.stderr
    gone = run(scripts, server, "drive_check.py", safe, url=f"http://127.0.0.1:{free_port()}")
    assert gone.returncode == 4 and "cannot reach" in gone.stderr


def test_batch_routes_ranks_the_candidates_and_exits_on_the_best(server, scripts, flat, tmp_path):
    routes = {"straight": [[5, 20], [35, 20]], "around": [[5, 20], [20, 30], [35, 20]], "far": [[5, 5], [35, 5]]}
    hazards = [{"x": 20, "y": 20, "radius": 1.5, "comment": "boulder"}]
    (tmp_path / "routes.json").write_text(json.dumps(routes))
    (tmp_path / "hazards.json").write_text(json.dumps(hazards))
    done = run(scripts, server, "batch_routes.py", flat["id"], tmp_path / "routes.json", tmp_path / "hazards.json")
    assert done.returncode == 0, done.stdout + done.stderr
    names = [line.split()[0] for line in done.stdout.splitlines()]
    assert sorted(names) == sorted(routes) and names[-1] == "straight"  # through the boulder: last, unusable
    assert done.stdout.splitlines()[-1].endswith("usable no")
    (tmp_path / "bad.json").write_text(json.dumps({"x": [[5, 20]]}))  # one waypoint: refused by the server
    refused = run(scripts, server, "batch_routes.py", flat["id"], tmp_path / "bad.json", tmp_path / "hazards.json")
    assert refused.returncode == 3 and "refused" in refused.stderr


def test_watch_plan_rechecks_after_a_colleagues_change(server, scripts, flat):
    plan = plan_with(server, flat, "cookbook watched", [(5, 20), (35, 20)])
    env = {"WITS_URL": server.url, "WITS_TOKEN": server.token, "PATH": "/usr/bin:/bin"}
    watcher = subprocess.Popen([sys.executable, str(scripts / "watch_plan.py"), str(plan), "--count", "1"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        assert watcher.stdout.readline().strip() == "watching"
        with server.client() as c:  # a colleague drops a boulder on the route
            assert c.post(f"/api/plans/{plan}/hazards", json={"x": 20, "y": 20, "radius": 1}).status_code == 201
        out, err = watcher.communicate(timeout=60)
    finally:
        watcher.kill()
    assert watcher.returncode == 2, out + err
    assert re.fullmatch(r"hazard_added by admin -> revision \d+: collision\n", out), out
