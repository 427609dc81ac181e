"""The proxy's tile cache (deploy/nginx/wits.conf.template, docs/deployment.md "Tile cache"), for real: a
wits server and Debian's nginx on free loopback ports, running the template with its upstream pointed at
the server. A tile is cached once for every user, yet each request is authenticated by the app first.

nginx missing: skipped, or failed under CI (``.ci/run`` installs it).
"""
import httpx
import pytest

from nginx import Nginx, proxied_server
from server import free_port

SYNTH = {"name": "cached", "seed": 7, "size_m": 60.0, "cell_size": 0.1}


@pytest.fixture(scope="module")
def stack(tmp_path_factory):
    yield from proxied_server(tmp_path_factory, "nginx")


@pytest.fixture(scope="module")
def terrain(stack):
    server, _proxy = stack
    with server.client() as c:
        r = c.post("/api/terrains/synthetic", json=SYNTH)
    assert r.status_code == 201, r.text
    record = r.json()
    assert record["status"] == "ready", record
    return record


def tile(record, z=1, x=0, y=0):
    return record["tiles"]["image"].format(layer="hillshade", z=z, x=x, y=y, format="png")


def through(proxy, token=None, **kw) -> httpx.Client:
    headers = {"Authorization": f"Bearer {token}"} if token else {}
    return httpx.Client(base_url=proxy.url, headers=headers, timeout=60, **kw)


def test_a_tile_is_cached_once_for_every_user(stack, terrain):
    server, proxy = stack
    url = tile(terrain)
    with through(proxy, server.token) as c:
        first, second = c.get(url), c.get(url)
        assert first.status_code == 200 and first.headers["x-cache-status"] == "MISS"
        assert second.status_code == 200 and second.headers["x-cache-status"] == "HIT"
        assert second.content == first.content and second.headers["etag"] == first.headers["etag"]
        assert second.headers["content-type"] == "image/png"
        # What the browser sees is still the app's own answer: private to it, immutable.
        assert second.headers["cache-control"] == "private, max-age=31536000, immutable"
        # The cached copy answers revalidations itself.
        again = c.get(url, headers={"If-None-Match": first.headers["etag"]})
        assert again.status_code == 304 and again.headers["x-cache-status"] == "HIT"
        # The same bytes as the app's, and the TileMatrixSet and height tiles are cached alike.
        with server.client() as direct:
            assert direct.get(url).content == first.content
        for other in (terrain["tiles"]["tms"], terrain["tiles"]["heights"].format(z=0, x=0, y=0)):
            assert [c.get(other).headers["x-cache-status"] for _ in range(2)] == ["MISS", "HIT"]
        # One cache entry per URL, whatever the credentials: a second user gets the first one's copy.
        with server.client() as admin:
            admin.post("/api/users", json={"username": "viewer1", "password": "viewer-pass-123", "role": "viewer"})
            token = admin.post("/api/users/viewer1/tokens", json={"name": "t"}).json()["token"]
    with through(proxy, token) as viewer:
        r = viewer.get(url)
        assert r.status_code == 200 and r.headers["x-cache-status"] == "HIT" and r.content == first.content


def test_a_cookie_session_gets_cached_tiles_too(stack, terrain):
    server, proxy = stack
    url = tile(terrain, z=1, x=1, y=0)
    with server.client() as admin:
        admin.post("/api/users", json={"username": "viewer2", "password": "viewer-pass-456", "role": "viewer"})
    with through(proxy) as browser:
        login = browser.post("/api/auth/login", json={"username": "viewer2", "password": "viewer-pass-456"})
        assert login.status_code == 200 and browser.cookies.get("wits_session")
        assert [browser.get(url).headers["x-cache-status"] for _ in range(2)] == ["MISS", "HIT"]
        browser.post("/api/auth/logout", headers={"X-CSRF-Token": login.json()["csrf_token"]})
        browser.cookies.set("wits_session", login.cookies["wits_session"])  # the closed session's cookie
        r = browser.get(url)
    assert r.status_code == 401 and r.json()["error"] == {
        "code": "unauthenticated", "field": None, "message": "the session has expired; log in again"}


def test_without_credentials_a_cached_tile_is_a_json_401(stack, terrain):
    server, proxy = stack
    url = tile(terrain, z=0)
    with through(proxy, server.token) as c:
        c.get(url)
        assert c.get(url).headers["x-cache-status"] == "HIT"
    with through(proxy) as anonymous:
        r = anonymous.get(url)
        assert r.status_code == 401 and r.headers["content-type"].startswith("application/json")
        assert r.headers["www-authenticate"] == "Bearer" and "x-cache-status" not in r.headers
        assert r.json()["error"]["code"] == "unauthenticated" and "image" not in r.headers["content-type"]
        assert r.json()["error"]["message"].startswith("authentication required")
        head = anonymous.head(url)
        assert head.status_code == 401 and not head.content
        # A token that never existed, and a cookie that names no session: refused alike.
        r = anonymous.get(url, headers={"Authorization": "Bearer not-a-token"})
        assert r.status_code == 401 and r.json()["error"]["message"] == "the token is unknown or revoked"
        r = anonymous.get(url, headers={"Cookie": "wits_session=forged"})
        assert r.status_code == 401 and r.json()["error"]["code"] == "unauthenticated"
    # The app's own 401 (any other endpoint) is passed on unchanged.
    with through(proxy) as anonymous:
        r = anonymous.get(f"/api/terrains/{terrain['id']}")
    assert r.status_code == 401 and r.json()["error"]["code"] == "unauthenticated"


def test_a_revoked_token_is_refused_at_once(stack, terrain):
    server, proxy = stack
    url = tile(terrain, z=2, x=1, y=1)
    with server.client() as admin:
        token = admin.post("/api/me/tokens", json={"name": "soon revoked"}).json()["token"]
        token_id = next(t["id"] for t in admin.get("/api/me/tokens").json() if t["name"] == "soon revoked")
    with through(proxy, token) as c:
        assert [c.get(url).status_code for _ in range(2)] == [200, 200]
        assert c.get(url).headers["x-cache-status"] == "HIT"
        with server.client() as admin:
            assert admin.delete(f"/api/me/tokens/{token_id}").status_code == 200
        r = c.get(url)  # no wait: the sub-request is never cached
    assert r.status_code == 401 and r.json()["error"]["message"] == "the token is unknown or revoked"


def test_other_answers_are_never_cached(stack, terrain):
    server, proxy = stack
    before = len(proxy.cached_files())
    tid, version = terrain["id"], terrain["version"]
    with through(proxy, server.token) as c:
        for path in (f"/api/terrains/{tid}", f"/api/terrains/{tid}/height?x=1&y=1", "/api/terrains",
                     "/api/auth/session", "/api/health"):
            answers = [c.get(path) for _ in range(2)]
            assert all(r.status_code == 200 and "x-cache-status" not in r.headers for r in answers), path
        # Under the tile prefix, only whole tiles are kept: a 404 is asked of the app every time.
        for path in (f"/api/terrains/{tid}/v/{'0' * 16}/hillshade/0/0/0.png",
                     f"/api/terrains/{tid}/v/{version}/hillshade/9/0/0.png",
                     f"/api/terrains/99999/v/{version}/tilematrixset"):
            answers = [c.get(path) for _ in range(2)]
            assert [r.status_code for r in answers] == [404, 404], path
            assert [r.headers["x-cache-status"] for r in answers] == ["MISS", "MISS"], path
            assert answers[1].json()["error"]["code"] == "not_found"
    assert len(proxy.cached_files()) == before
    # Every file in the cache is a tile's: the key is the URI alone, never credentials.
    for path in proxy.cached_files():
        key = next(line for line in path.read_bytes().split(b"\n") if line.startswith(b"KEY: "))
        assert key.startswith(f"KEY: /api/terrains/{tid}/v/{version}/".encode()), key
        assert server.token.encode() not in path.read_bytes()


def test_no_replica_is_the_json_503_for_tiles_too(tmp_path):
    proxy = Nginx(tmp_path, free_port())  # nothing listens there
    try:
        with through(proxy, "some-token") as c:
            for path in ("/api/terrains/1/v/0123456789abcdef/hillshade/0/0/0.png", "/api/terrains/1"):
                r = c.get(path)
                assert r.status_code == 503, (path, r.text)
                assert r.json()["error"]["code"] == "unavailable", path
    finally:
        proxy.stop()
