"""The terrains a server process keeps (terrains.loading.TerrainCache): each loaded once, however many
requests ask for it at the same moment.

Eight clients editing one plan right after it was opened each asked for its terrain before the first
had it loaded, and each one generated (or opened) the whole terrain again: eight copies in memory and
eight times the CPU, measured as 15 s of a 56 s test run in tests/test_no_lost_updates.py.
"""
import threading

import numpy as np
import rasterio
from rasterio.transform import from_origin

from wits.errors import WitsError
from wits.storage.models import TerrainRecord
from wits.terrains.loading import TerrainCache


def synthetic_record(record_id, size_m=60.0):
    return TerrainRecord(id=record_id, name="cached", kind="synthetic", status="ready", version="",
                         params={"seed": record_id, "size_m": size_m, "cell_size": 0.1})


def at_once(get, n=8):
    """``get()`` in ``n`` threads released together; their answers (or exceptions)."""
    start, answers = threading.Barrier(n), [None] * n

    def run(i):
        start.wait()
        try:
            answers[i] = get()
        except Exception as e:  # noqa: BLE001 - the test looks at what each one got
            answers[i] = e

    threads = [threading.Thread(target=run, args=(i,)) for i in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    return answers


def test_requests_asking_at_once_share_one_load(tmp_path):
    cache = TerrainCache(tmp_path)
    record = synthetic_record(7)
    answers = at_once(lambda: cache.get(record))
    assert all(a is answers[0] for a in answers), "the terrain was loaded more than once"
    assert answers[0].shape == (600, 600)
    assert cache.get(record) is answers[0]


def test_a_load_that_fails_fails_every_waiter_and_the_next_request_tries_again(tmp_path):
    cache = TerrainCache(tmp_path)
    missing = TerrainRecord(id=3, name="not yet there", kind="file", status="ready", version="",
                            params={"sources": {"dem": {"gdal_path": str(tmp_path / "gone.tif")}}})
    answers = at_once(lambda: cache.get(missing), n=4)
    assert all(isinstance(a, WitsError) for a in answers), answers
    write_dem(tmp_path / "gone.tif")  # the file is there now: tried again, not the failure remembered
    assert cache.get(missing).shape == (50, 40)


def write_dem(path):
    z = np.linspace(0, 1, 50 * 40, dtype=np.float32).reshape(50, 40)
    with rasterio.open(path, "w", driver="GTiff", width=40, height=50, count=1, dtype="float32",
                       transform=from_origin(0.0, 50.0, 1.0, 1.0)) as dst:
        dst.write(z, 1)
