"""The first tile requests of a fresh server, arriving together, are all answered.

Each request runs in its own worker thread, and the first of them imports rio-tiler; two threads
importing its circular modules at once used to see a partially initialised ``rio_tiler.io``
("cannot import name 'AsyncBaseReader'") and answer 500.
"""
from concurrent.futures import ThreadPoolExecutor

from server import Server


def test_simultaneous_first_tile_requests_all_succeed(tmp_path):
    server = Server(tmp_path)
    try:
        with server.client() as c:
            terrain = c.get("/api/terrains").json()[0]
            assert terrain["status"] == "ready", terrain
            tiles = terrain["tiles"]
            z = tiles["height_zoom"]
            urls = [tiles["heights"].format(z=z, x=0, y=0)] * 4
            for layer in tiles["layers"]:
                urls += [tiles["image"].format(layer=layer, format=tiles["formats"][layer], z=z, x=0, y=0)] * 4
            with ThreadPoolExecutor(len(urls)) as pool:
                answers = list(pool.map(lambda url: c.get(url), urls))
        assert [r.status_code for r in answers] == [200] * len(urls), [r.text[:200] for r in answers]
    finally:
        server.stop()
