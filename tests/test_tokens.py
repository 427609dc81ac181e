"""API tokens (docs/security.md): ``wits_`` and 40 base62 characters, so secret scanners can find a leaked
one and no command line takes it for an option; an optional expiry; listed by their first characters;
tokens made before (any other form, e.g. the bootstrap token) keep working. On the worker's shared
servers (SQLite and PostgreSQL), and the CLI with such a token."""
import os
import re
import subprocess
import sys
from datetime import datetime, timedelta, timezone

import sqlalchemy as sa

from server import shared_plan_fixtures, user_on

FORM = re.compile(r"wits_[0-9A-Za-z]{40}")


server, admin, _terrain = shared_plan_fixtures("tokens.terrain", 12)


def test_tokens_have_the_recognisable_form_and_are_listed_by_their_start(admin, server):
    user_on(admin, "tok-tia", "planner", "a long enough password")
    made = [admin.post("/api/users/tok-tia/tokens", json={"name": f"t{k}"}).json()["token"] for k in range(20)]
    assert all(FORM.fullmatch(t) for t in made), made
    with server.client(token=made[0]) as tia:
        assert tia.get("/api/me").json()["username"] == "tok-tia"
        mine = tia.post("/api/me/tokens", json={"name": "laptop"}).json()
        assert FORM.fullmatch(mine["token"]) and mine["expires_at"] is None
        listed = {t["name"]: t for t in tia.get("/api/me/tokens").json()}
    assert listed["laptop"]["prefix"] == mine["token"][:9] and listed["laptop"]["expires_at"] is None
    assert all(mine["token"] not in str(t) for t in listed.values())  # never the secret itself
    assert server.token == "test-admin-token" and admin.get("/api/me").status_code == 200  # an older form works


def test_a_token_with_an_expiry_works_until_then(admin, server):
    user_on(admin, "tok-tia", "planner", "a long enough password")
    r = admin.post("/api/users/tok-tia/tokens", json={"name": "week", "expires_in_days": 7.0})
    assert r.status_code == 201, r.text
    expires = datetime.fromisoformat(r.json()["expires_at"])
    assert timedelta(days=6.99) < expires - datetime.now(timezone.utc) < timedelta(days=7.01)
    with server.client(token=r.json()["token"]) as tia:
        assert tia.get("/api/me").status_code == 200
        # As a week later: the expiry moved into the past in the database.
        engine = sa.create_engine(server.database_url or f"sqlite:///{server.data_dir / 'wits.db'}")
        with engine.begin() as conn:
            conn.execute(sa.text("UPDATE api_tokens SET expires_at = :t WHERE name = 'week'"),
                         {"t": datetime.now(timezone.utc) - timedelta(seconds=1)})
        engine.dispose()
        refused = tia.get("/api/me")
        assert refused.status_code == 401 and refused.json()["error"]["code"] == "unauthenticated"
    for bad in (0, 3651, "soon", 1.5):
        r = admin.post("/api/me/tokens", json={"expires_in_days": bad})
        assert r.status_code == 422 and r.json()["error"]["field"] == "expires_in_days", r.text


def test_the_cli_takes_a_new_token_as_any_other_argument(admin, server, tmp_path):
    token = admin.post("/api/me/tokens", json={"name": "cli"}).json()["token"]
    plan = admin.get("/api/plans").json()[0]
    out = tmp_path / "plan.json"
    env = {k: v for k, v in os.environ.items() if not k.startswith("WITS_")}
    run = subprocess.run([sys.executable, "-m", "wits.cli", "plan", "export", str(plan["id"]), "--format", "plan.json",
                          "-o", str(out), "--url", server.url, "--token", token], capture_output=True, text=True,
                         timeout=120, env=env)
    assert run.returncode == 0, run.stderr
    assert out.read_text().startswith("{")
