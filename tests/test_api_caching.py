"""Terrain images and heights are encoded once and revalidated by ETag (a terrain never changes)."""
import time

import pytest

from server import shared_server


@pytest.fixture(scope="module")
def server(request):
    return shared_server(request)


def test_the_overhead_image_is_encoded_once_and_revalidated(server):
    with server.client() as c:
        tid = c.get("/api/plans").json()[0]["terrain_id"]
        t0 = time.perf_counter()
        first = c.get(f"/api/terrains/{tid}/image?max_size=2048")
        cold = time.perf_counter() - t0
        assert first.status_code == 200 and first.headers["content-type"] == "image/png"
        etag = first.headers["etag"]
        assert "max-age" in first.headers["cache-control"] and "private" in first.headers["cache-control"]
        t0 = time.perf_counter()
        again = c.get(f"/api/terrains/{tid}/image?max_size=2048")
        warm = time.perf_counter() - t0
        assert again.content == first.content and again.headers["etag"] == etag
        assert warm < cold  # served from the cache, not encoded again
        r = c.get(f"/api/terrains/{tid}/image?max_size=2048", headers={"If-None-Match": etag})
        assert r.status_code == 304 and r.content == b""
        other = c.get(f"/api/terrains/{tid}/image?max_size=256")
        assert other.headers["etag"] != etag and other.content != first.content  # one entry per size


def test_heights_carry_an_etag_per_level(server):
    with server.client() as c:
        tid = c.get("/api/plans").json()[0]["terrain_id"]
        a = c.get(f"/api/terrains/{tid}/heights?level=1")
        b = c.get(f"/api/terrains/{tid}/heights")
        assert a.status_code == b.status_code == 200 and a.headers["etag"] != b.headers["etag"]
        r = c.get(f"/api/terrains/{tid}/heights?level=1", headers={"If-None-Match": a.headers["etag"]})
        assert r.status_code == 304


def test_a_cached_answer_still_needs_a_login(server):
    with server.client() as c:
        tid = c.get("/api/plans").json()[0]["terrain_id"]
        etag = c.get(f"/api/terrains/{tid}/image").headers["etag"]
    import httpx

    r = httpx.get(f"{server.url}/api/terrains/{tid}/image", headers={"If-None-Match": etag})
    assert r.status_code == 401


def test_large_answers_are_gzipped_for_clients_that_accept_it_and_images_are_not(admin, server):
    """A simulation is MBs of JSON: gzip when the client accepts it (identical content once decoded), plain
    otherwise; PNG tiles and images are compressed already and sent as they are."""
    import gzip

    import httpx

    terrain_id = admin.get("/api/plans").json()[0]["terrain_id"]
    plan = admin.post("/api/plans", json={"name": "caching.gzip", "terrain_id": terrain_id}).json()
    r = admin.put(f"/api/plans/{plan['id']}/waypoints", json={"revision": plan["revision"], "waypoints": [
        {"x": 10, "y": 10}, {"x": 60, "y": 30}]})
    assert r.status_code == 200, r.text
    with httpx.Client(base_url=server.url, headers={"Authorization": f"Bearer {server.token}"}, timeout=60) as raw:
        zipped = raw.get(f"/api/plans/{plan['id']}/simulation", headers={"Accept-Encoding": "gzip"})
        plain = raw.get(f"/api/plans/{plan['id']}/simulation", headers={"Accept-Encoding": "identity"})
        assert zipped.headers.get("content-encoding") == "gzip" and "content-encoding" not in plain.headers
        assert zipped.json() == plain.json() and "accept-encoding" in zipped.headers["vary"].lower()
        assert len(zipped.content) == len(plain.content)  # httpx decoded it; the wire carried far less:
        with raw.stream("GET", f"/api/plans/{plan['id']}/simulation", headers={"Accept-Encoding": "gzip"}) as s:
            wire = b"".join(s.iter_raw())
        assert len(wire) < len(plain.content) / 2 and gzip.decompress(wire) == plain.content  # ~2.9x here
        image = raw.get(f"/api/terrains/{plan['terrain_id']}/image", headers={"Accept-Encoding": "gzip"})
        assert image.headers["content-type"] == "image/png" and "content-encoding" not in image.headers
        grid = raw.get(f"/api/terrains/{plan['terrain_id']}/heights", params={"level": 0},
                       headers={"Accept-Encoding": "gzip"})  # float32: little to gain for much CPU
        assert len(grid.content) > 1_000_000 and "content-encoding" not in grid.headers
