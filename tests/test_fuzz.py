"""Schemathesis against a real server: every operation of /api/openapi.json, authenticated as an admin.

No answer may be a 5xx, and every answer must be one the document describes: its status, its content
type, its headers, its body's schema. Invalid requests (schemathesis' negative mode) must be refused
with a 4xx, an undeclared method with 405 and Allow, a request without credentials with 401. Both
backends: PostgreSQL refuses values SQLite stores (a NUL in text, an id beyond 32 bits).

Two kinds of sequences reach real resources, not only 404s: schemathesis' stateful run follows the links
it infers between operations (create a plan, then read, patch, delete it), and an explicit chain adds,
reads, updates and deletes hazards with generated bodies, checking what each step answers.

``WITS_FUZZ_EXAMPLES`` bounds the examples per operation: small and derandomized in ``make test``,
large and random under ``make fuzz`` (``WITS_FUZZ_RANDOM=1``). See docs/testing.md.
"""
import json
import os
from pathlib import Path

import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.errors import FlakyStrategyDefinition

from server import Server

EXAMPLES = int(os.environ.get("WITS_FUZZ_EXAMPLES", "5"))
RANDOM = os.environ.get("WITS_FUZZ_RANDOM") == "1"
COMMITTED = Path(__file__).resolve().parents[1] / "shared-schemas" / "openapi.json"
FUZZ_SETTINGS = settings(max_examples=EXAMPLES, deadline=None, derandomize=not RANDOM, database=None,
                         suppress_health_check=list(HealthCheck))

# pytest needs the operations before any server runs, so they come from the committed document; the
# server fixture asserts that the running server serves exactly that document.
schema = schemathesis.openapi.from_path(COMMITTED)

# A 422 for schema-valid input is right here: the domain checks what JSON Schema cannot say (a waypoint
# lies on the terrain, a rover name exists, safe_distance > collision_distance).
# The only required header is the DELETEs' If-Match, and without it the answer is 428 Precondition
# Required (RFC 6585: made for a missing If-Match, and documented on both operations); schemathesis'
# missing-header check accepts only 400, 401, 403, 406, 415 or 422. The 428 itself is asserted in
# test_openapi_models.py.
EXCLUDED_CHECKS = [schemathesis.checks.positive_data_acceptance, schemathesis.checks.missing_required_header]

MAX_CELLS, MAX_SIDE_M = 512, 200.0  # a synthetic terrain of the fuzzer's; see _affordable
SIDE_M = 40.0  # the chain's terrain


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def server(request, tmp_path_factory):
    url = request.getfixturevalue("postgres").new_database() if request.param == "postgresql" else None
    data = tmp_path_factory.mktemp("wits-fuzz")
    # Jobs the fuzzer submits stay queued: a 2000 m terrain would take the CPU for minutes.
    # No runner, so jobs (terrain preparations too) stay queued: a limit the fuzzing would reach at once
    # would answer every later upload and job 429 (documented) and leave their other answers untried.
    # No demo plan: the operations on plan 1 (detect, repair, simulate) reach the chain's plan instead, a route
    # on a 40 m terrain of 0.2 m (40 k cells) rather than the demo's 100 m of 0.1 m (1 M cells, a second a
    # detection); what the fuzzing tests is the answers, not the size of the work behind them.
    s = Server(data, database_url=url, WITS_JOB_RUNNER="0", WITS_JOBS_PER_USER="1000000", WITS_DEMO_PLAN="0")
    with s.client() as admin:
        served = admin.get("/api/openapi.json")
        assert served.status_code == 200
        assert served.json() == json.loads(COMMITTED.read_text()), "stale shared-schemas/: run make schemas"
        # The fuzzer is an admin of its own, so revoking its tokens never touches the bootstrap admin's.
        r = admin.post("/api/users", json={"username": "fuzzer", "password": "fuzzer-password", "role": "admin"})
        assert r.status_code == 201, r.text
        s.fuzz_token = admin.post("/api/users/fuzzer/tokens", json={"name": "fuzzing"}).json()["token"]
        terrain = admin.post("/api/terrains/synthetic", json={"seed": 4, "size_m": SIDE_M, "cell_size": 0.2})
        plan = admin.post("/api/plans", json={"name": "chain", "terrain_id": terrain.json()["id"]})
        s.chain_plan = plan.json()["id"]
        route = [{"x": 5, "y": 8}, {"x": 20, "y": 22}, {"x": 35, "y": 30}]
        routed = admin.put(f"/api/plans/{s.chain_plan}/waypoints",
                           json={"waypoints": route, "revision": plan.json()["revision"]})
        assert routed.status_code == 200, routed.text
        rock = admin.post(f"/api/plans/{s.chain_plan}/hazards",
                          json={"x": 20, "y": 20, "radius": 1.5, "comment": "rock"})
        assert rock.status_code == 201, rock.text
    with s.client(token=s.fuzz_token) as fuzzer:
        s.fuzz_token_id = fuzzer.get("/api/me/tokens").json()[0]["id"]
    s.auth = {"Authorization": f"Bearer {s.fuzz_token}"}
    yield s
    s.stop()
    assert "Traceback" not in (data / "server.log").read_text(), "the server logged an exception"


def _affordable(case, server) -> None:
    """Keep a generated request to what the fuzzer can afford to send hundreds of times.

    Revoking the fuzzer's own token would end the run in 401s: that id is moved out of the way (other
    ids, existing or not, are fuzzed). A synthetic terrain may be 8192² cells or 2 km a side, but costs
    up to minutes and GiBs (its rocks grow with the area): the fuzzer's stay within MAX_SIDE_M and
    MAX_CELLS a side, so the run stays about the API and not the generator.
    """
    if case.operation.path == "/api/me/tokens/{token_id}" and case.path_parameters:
        if case.path_parameters.get("token_id") == server.fuzz_token_id:
            case.path_parameters["token_id"] = server.fuzz_token_id + 1_000_000
    positive = case.meta is None or case.meta.generation.mode == schemathesis.GenerationMode.POSITIVE
    body = case.body if isinstance(getattr(case, "body", None), dict) else {}
    size, cell = body.get("size_m", 100.0), body.get("cell_size", 0.1)  # left out: the defaults
    if case.operation.path == "/api/terrains/synthetic" and positive and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0 for v in (size, cell)):
        body["size_m"] = min(size, MAX_SIDE_M)
        body["cell_size"] = max(cell, body["size_m"] / MAX_CELLS)


@schema.parametrize()
@FUZZ_SETTINGS
def test_every_operation_answers_as_documented(case, server):
    _affordable(case, server)
    case.call_and_validate(base_url=server.url, headers=server.auth, excluded_checks=EXCLUDED_CHECKS, timeout=60)


def test_stateful_sequences_answer_as_documented(server):
    live = schemathesis.openapi.from_url(server.url + "/api/openapi.json",
                                         headers={"Authorization": f"Bearer {server.token}"})
    live.config.update(base_url=server.url, headers=server.auth, request_timeout=60)
    calls, failures = [], []

    class Sequences(live.as_state_machine()):
        def before_call(self, case):
            _affordable(case, server)

        def after_call(self, response, case):
            calls.append((case.operation.label, response.status_code))

        def validate_response(self, response, case, additional_checks=None, **kwargs):
            try:
                case.validate_response(response, excluded_checks=EXCLUDED_CHECKS, transport_kwargs=kwargs)
            except Exception as failure:  # kept: Hypothesis' replay of it may end in FlakyStrategyDefinition
                failures.append(failure)
                raise

    runs = settings(FUZZ_SETTINGS, max_examples=max(EXAMPLES, 3), stateful_step_count=8)
    for _ in range(max(4, EXAMPLES // 10)):
        try:
            Sequences.run(settings=runs)
            break
        except FlakyStrategyDefinition:
            # The server's state is outside Hypothesis' control: a replayed sequence may find a bundle
            # empty that was full before. Not a failure of the API (check failures raise otherwise);
            # the schemathesis CLI restarts the run likewise, and so does this, a bounded number of times.
            continue
    if failures:
        raise failures[0]
    assert len(calls) >= 10, calls
    assert any(status < 300 for label, status in calls if label.startswith(("POST", "PUT", "PATCH"))), calls


def _on_terrain(body: dict) -> dict:
    """A generated hazard moved onto the chain's terrain (the domain refuses one off it, 422)."""
    return {**body, "x": body["x"] % SIDE_M, "y": body["y"] % SIDE_M, "revision": None}


HAZARDS = "/api/plans/{plan_id}/hazards"


@FUZZ_SETTINGS
@given(data=st.data())
def test_hazard_chain_with_generated_bodies(server, data):
    """Add, read, update, delete, read again: each answer as documented and as the request implies."""
    add_op, one_op = schema[HAZARDS]["POST"], schema[HAZARDS + "/{hazard_id}"]
    path = {"plan_id": server.chain_plan}
    with server.client(token=server.fuzz_token) as c:
        revision = c.get(f"/api/plans/{server.chain_plan}").json()["revision"]

        def send(operation, body=None, revision=None, **params):
            case = data.draw(operation.as_strategy(path_parameters={**path, **params}))
            case.headers = {"If-Match": f'"{revision}"'} if revision is not None else {}
            if body is not None:
                case.body = body
            response = case.call(base_url=server.url, headers=server.auth, timeout=60)
            case.validate_response(response, excluded_checks=EXCLUDED_CHECKS)
            return response

        sent = _on_terrain(data.draw(add_op.as_strategy(path_parameters=path)).body)
        added = send(add_op, sent, revision)
        assert added.status_code == 201, added.text
        hazard = added.json()["hazard"]
        assert added.json()["revision"] == revision + 1
        assert (hazard["x"], hazard["y"], hazard["radius"]) == (sent["x"], sent["y"], sent["radius"])
        assert (hazard["comment"], hazard["source"]) == (sent.get("comment", ""), sent.get("source", "manual"))
        assert send(one_op["GET"], hazard_id=hazard["id"]).json() == hazard
        change = _on_terrain(data.draw(one_op["PUT"].as_strategy(path_parameters={**path, "hazard_id": 1})).body)
        updated = send(one_op["PUT"], change, revision + 1, hazard_id=hazard["id"])
        assert updated.status_code == 200 and updated.json()["revision"] == revision + 2, updated.text
        assert updated.json()["hazard"]["radius"] == change["radius"]
        deleted = send(one_op["DELETE"], None, revision + 2, hazard_id=hazard["id"])
        assert deleted.status_code == 200 and deleted.json()["revision"] == revision + 3, deleted.text
        assert send(one_op["GET"], hazard_id=hazard["id"]).status_code == 404
