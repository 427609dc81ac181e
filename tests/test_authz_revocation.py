"""Taking rights away works at once, on every server process: revoked tokens, closed sessions,
removed plan roles. And a role on one plan gives rights on that plan only."""
import httpx
import pytest
from websockets.exceptions import ConnectionClosedError
from websockets.sync.client import connect

from server import shared_pair, user_on

PASSWORD = "a long revocation password"


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def servers(request):
    """Two server processes on one database, with users rev_rita (scientist) and rev_otto (viewer)."""
    first, second = shared_pair(request)
    with first.client() as admin:
        for name, role in (("rev_rita", "scientist"), ("rev_otto", "viewer")):
            user_on(admin, name, role, PASSWORD)
    return first, second


def token_for(server, username) -> str:
    with server.client() as admin:
        return admin.post(f"/api/users/{username}/tokens", json={"name": "t"}).json()["token"]


def token_id(client) -> int:
    return client.get("/api/me/tokens").json()[-1]["id"]  # the newest: the one the client holds


def plan_of(server) -> dict:
    with server.client() as admin:
        return admin.get("/api/plans").json()[0]


def test_a_revoked_token_is_refused_at_once_by_both_processes(servers):
    first, second = servers
    secret = token_for(first, "rev_rita")
    with first.client(secret) as one, second.client(secret) as two:
        assert one.get("/api/me").status_code == 200 and two.get("/api/me").status_code == 200  # both have seen it
        assert one.delete(f"/api/me/tokens/{token_id(one)}").status_code == 200
        for client in (one, two):
            r = client.get("/api/me")
            assert r.status_code == 401 and r.json()["error"]["code"] == "unauthenticated"
            assert client.post(f"/api/plans/{plan_of(first)['id']}/hazards",
                               json={"x": 20, "y": 20, "radius": 1}).status_code == 401
    url = second.url.replace("http", "ws") + f"/api/plans/{plan_of(first)['id']}/events"
    with connect(url, additional_headers={"Authorization": f"Bearer {secret}"}, open_timeout=10) as ws:
        with pytest.raises(ConnectionClosedError) as closed:
            ws.recv(timeout=10)
    assert closed.value.rcvd.code == 4401  # the socket's "401"


def test_nobody_revokes_another_users_token(servers):
    first, second = servers
    ritas, ottos = token_for(first, "rev_rita"), token_for(first, "rev_otto")
    with first.client(ritas) as rita, second.client(ottos) as otto:
        otto_token = token_id(otto)
        assert rita.delete(f"/api/me/tokens/{otto_token}").status_code == 404  # not hers: as if it did not exist
        assert otto.get("/api/me").json()["username"] == "rev_otto"
        assert otto.delete(f"/api/me/tokens/{otto_token}").status_code == 200
        assert rita.delete(f"/api/me/tokens/{otto_token}").status_code == 404
        assert rita.get("/api/me").status_code == 200


def test_a_closed_session_is_refused_by_the_other_process(servers):
    first, second = servers
    with httpx.Client(base_url=first.url) as browser:
        assert browser.post("/api/auth/login", json={"username": "rev_rita", "password": PASSWORD}).status_code == 200
        cookie = browser.cookies.get("wits_session")
        with httpx.Client(base_url=second.url, cookies={"wits_session": cookie}) as elsewhere:
            assert elsewhere.get("/api/me").status_code == 200
            assert browser.post("/api/auth/logout").status_code == 200
            assert elsewhere.get("/api/me").status_code == 401


def test_a_removed_plan_role_stops_at_once_and_a_plan_role_stays_on_its_plan(servers):
    first, second = servers
    with first.client() as admin:
        terrain = plan_of(first)["terrain_id"]
        mine = admin.post("/api/plans", json={"name": "otto's", "terrain_id": terrain}).json()
        other = admin.post("/api/plans", json={"name": "not otto's", "terrain_id": terrain}).json()
        assert admin.put(f"/api/plans/{mine['id']}/members/rev_otto", json={"role": "planner"}).status_code == 200
    with second.client(token_for(first, "rev_otto")) as otto:
        renamed = otto.patch(f"/api/plans/{mine['id']}", json={"name": "otto's drive", "revision": mine["revision"]})
        assert renamed.status_code == 200  # a planner on his plan ...
        assert otto.put(f"/api/plans/{mine['id']}/members/rev_rita", json={"role": "viewer"}).status_code == 200
        assert otto.patch(f"/api/plans/{other['id']}", json={"name": "x", "revision": other["revision"]}
                          ).status_code == 403  # ... and on no other
        assert otto.post("/api/plans", json={"name": "new", "terrain_id": terrain}).status_code == 403
        assert otto.post("/api/terrains/synthetic", json={"size_m": 10, "cell_size": 0.5}).status_code == 403
        with first.client() as admin:
            assert admin.delete(f"/api/plans/{mine['id']}/members/rev_otto").status_code == 200
        r = otto.patch(f"/api/plans/{mine['id']}", json={"name": "again", "revision": renamed.json()["revision"]})
        assert r.status_code == 403 and r.json()["error"]["code"] == "forbidden"
        assert otto.get(f"/api/plans/{mine['id']}").status_code == 200  # still a viewer, as everyone
