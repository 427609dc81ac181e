"""The simulation columns as an Arrow IPC stream (content negotiation) decode to exactly the JSON answer:
for the plan's simulation, its state and the stateless simulate, on the shared SQLite server, read with
pyarrow here and by wits.Client."""
import gzip
import math

import httpx
import numpy as np
import pyarrow as pa
import pytest

import wits
from server import shared_server
from wits.plans.columnar import MEDIA_TYPE, from_arrow

ROUTE = [{"x": 5, "y": 20}, {"x": 35, "y": 20}, {"x": 35, "y": 8}]


@pytest.fixture(scope="module")
def server(request):
    return shared_server(request)


@pytest.fixture(scope="module")
def plan(server):
    """A plan whose drive leaves the terrain at its end (null poses, NaN in numpy) and passes a rock."""
    with server.client() as c:
        terrain = c.post("/api/terrains/synthetic", json={"name": "arrow.terrain", "seed": 8, "size_m": 40,
                                                          "cell_size": 0.1}).json()
        plan = c.post("/api/plans", json={"name": "arrow.plan", "terrain_id": terrain["id"]}).json()
        c.post(f"/api/plans/{plan['id']}/hazards", json={"x": 20, "y": 21, "radius": 1, "comment": "rock",
                                                         "revision": plan["revision"]}).raise_for_status()
        c.put(f"/api/plans/{plan['id']}/waypoints", json={"waypoints": ROUTE + [{"x": 39.95, "y": 8}],
                                                          "revision": plan["revision"] + 1}).raise_for_status()
    return {"id": plan["id"], "terrain": terrain["id"]}


def both(server, method, path, **kwargs):
    """The JSON answer and the Arrow answer of one request."""
    auth = {"Authorization": f"Bearer {server.token}"}
    as_json = httpx.request(method, server.url + path, headers=auth, timeout=60, **kwargs)
    as_arrow = httpx.request(method, server.url + path, headers={**auth, "Accept": MEDIA_TYPE}, timeout=60, **kwargs)
    assert as_json.status_code == as_arrow.status_code == 200, (as_json.text, as_arrow.text[:200])
    assert as_json.headers["content-type"] == "application/json"
    assert as_arrow.headers["content-type"] == MEDIA_TYPE and "Accept" in as_arrow.headers["vary"]
    return as_json.json(), as_arrow.content


@pytest.mark.parametrize("what", ["simulation", "state", "simulate"])
def test_the_arrow_stream_decodes_to_exactly_the_json_answer(server, plan, what):
    if what == "simulate":
        document, stream = both(server, "POST", "/api/simulate", json={"terrain_id": plan["terrain"],
                                                                       "waypoints": ROUTE, "step": 0.1})
    else:
        document, stream = both(server, "GET", f"/api/plans/{plan['id']}/{what}")
    assert from_arrow(stream) == document
    samples = document["simulation"]["samples"] if what == "state" else document["samples"]
    assert None in samples["z"] or what == "simulate"  # the nulls travel as Arrow nulls
    table = pa.ipc.open_stream(stream).read_all()
    assert table.num_rows == len(samples["s"]) and table.schema.field("wheel_z").type == pa.list_(pa.float64(), 6)
    assert table.schema.field("flags").type == pa.int32()


def test_a_plan_without_a_route_has_no_columns_in_either_form(server, plan):
    with server.client() as c:
        bare = c.post("/api/plans", json={"name": "arrow.bare", "terrain_id": plan["terrain"]}).json()
    document, stream = both(server, "GET", f"/api/plans/{bare['id']}/simulation")
    assert document["samples"] is None and from_arrow(stream) == document


def test_gzip_of_the_arrow_stream_is_the_stream(server, plan):
    url = f"{server.url}/api/plans/{plan['id']}/simulation"
    headers = {"Authorization": f"Bearer {server.token}", "Accept": MEDIA_TYPE}
    plain = httpx.get(url, headers={**headers, "Accept-Encoding": "identity"})
    with httpx.stream("GET", url, headers={**headers, "Accept-Encoding": "gzip"}) as packed:
        raw = b"".join(packed.iter_raw())
    assert packed.headers["content-encoding"] == "gzip" and gzip.decompress(raw) == plain.content


def same_columns(a, b):
    assert set(a) == set(b)
    for name in a:
        x, y = a[name], b[name]
        assert x.dtype == y.dtype and x.shape == y.shape, name
        if x.dtype.kind == "f":
            np.testing.assert_array_equal(x, y, err_msg=name)  # NaN where NaN, inf where inf
        else:
            assert (x == y).all(), name


def test_the_client_reads_the_arrow_form_into_the_same_numpy_columns(server, plan):
    with wits.Client(server.url, server.token) as client:
        sim = client.simulation(plan["id"])
        state = client.plan_state(plan["id"])
        drawn = client.simulate(plan["terrain"], ROUTE, step=0.1)
    with server.client() as c:
        sim_json = wits.client.Simulation.from_json(c.get(f"/api/plans/{plan['id']}/simulation").json())
        drawn_json = wits.client.Simulation.from_json(c.post("/api/simulate", json={
            "terrain_id": plan["terrain"], "waypoints": ROUTE, "step": 0.1}).json())
    same_columns(sim.samples, sim_json.samples)
    same_columns(state.simulation.samples, sim_json.samples)
    same_columns(drawn.samples, drawn_json.samples)
    assert np.isnan(sim.samples.z).any() and math.isfinite(sim.samples.margin_m[0])
    assert (sim.segments, sim.summary, sim.revision) == (sim_json.segments, sim_json.summary, sim_json.revision)
    assert [h.comment for h in state.hazards] == ["rock"]


def test_a_stream_that_is_not_ours_is_a_server_error():
    with pytest.raises(wits.client.ServerError):
        wits.client.Simulation.from_arrow(b"not an arrow stream")


def test_the_web_apps_decoder_gives_the_json_answer(server, plan):
    """frontend/tests/live/columns.live.ts, run by Vitest in Node against this server."""
    import os
    import subprocess
    from pathlib import Path

    frontend = Path(__file__).resolve().parents[1] / "frontend"
    env = {**os.environ, "WITS_URL": server.url, "WITS_TOKEN": server.token, "WITS_PLAN": str(plan["id"]),
           "WITS_TERRAIN": str(plan["terrain"]), "CI": "true"}
    run = subprocess.run(["npx", "vitest", "run", "--config", "vitest.live.config.ts"],
                         cwd=frontend, env=env, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert "3 passed" in run.stdout, run.stdout[-2000:]
