"""After the warm-up, the product's own calls compile nothing (issue 24, "the first minute").

A numba kernel is compiled once per signature: a read-only array (a memory-mapped DEM), a strided one
(a detection tile) or one of another dtype is a new signature, and on a fresh install its first call
waits 10-16 s for the compiler even though the server said it was ready. So the terrains a server
really holds, registered ones too (memory-mapped, with nodata, larger than one detection tile), must
reach only the signatures :func:`wits.warmup.warm_up` made. Counted in this process: every dispatcher
of ``wits`` and the signatures it has before and after.
"""
import sys

import numpy as np
import rasterio
from numba.core.registry import CPUDispatcher
from rasterio.transform import from_origin

from wits.detect import detect_hazards
from wits.terrain.grid import Terrain
from wits.traverse import Hazard, simulate
from wits.warmup import warm_up


def signatures() -> dict[str, int]:
    found = {}
    for name, module in list(sys.modules.items()):
        if name == "wits" or name.startswith("wits."):
            for value in vars(module).values():
                if isinstance(value, CPUDispatcher):
                    found[f"{value.py_func.__module__}.{value.py_func.__qualname__}"] = len(value.overloads)
    return found


def registered_dem(path, side=1100, cell=0.25):
    """A GeoTIFF as a mission would register it: float32, a nodata hole, over two detection tiles a side."""
    yy, xx = np.mgrid[0:side, 0:side]
    z = (0.3 * np.sin(xx / 17.0) * np.cos(yy / 23.0) + 0.01 * xx).astype(np.float32)
    z[500:520, 600:640] = -32768.0
    with rasterio.open(path, "w", driver="GTiff", width=side, height=side, count=1, dtype="float32",
                       nodata=-32768.0, transform=from_origin(0.0, side * cell, cell, cell)) as dst:
        dst.write(z, 1)
    return path


def drive_everything(terrain):
    x0, y0, x1, y1 = terrain.bounds

    def at(fx, fy):
        return (x0 + fx * (x1 - x0), y0 + fy * (y1 - y0))
    route = [at(0.1, 0.1), at(0.6, 0.15), at(0.75, 0.7)]
    hx, hy = at(0.3, 0.12)
    hazards = [Hazard(x=hx, y=hy, radius=1.0)]
    for mode in ("small_angle", "exact"):
        simulate(terrain, "m2020", route, hazards, step=0.5, mode=mode)
    terrain.height(np.array([3.0, 40.5]), np.array([5.0, 60.5]))
    terrain.height(3.0, 4.0)
    terrain.overhead_image(max_size=512)
    detect_hazards(terrain, "m2020")


def test_the_terrains_a_server_holds_need_no_signature_the_warm_up_did_not_make(tmp_path):
    warm_up()
    before = signatures()
    mapped = Terrain.open(registered_dem(tmp_path / "dem.tif"), memory_map=True, cache_dir=tmp_path / "cache")
    assert not mapped.in_memory and np.isnan(mapped.z[510, 610])
    # Small enough that the pose solvers read the mapped heights themselves, not a crop's copy of them.
    small = Terrain.open(registered_dem(tmp_path / "small.tif", side=200), memory_map=True, cache_dir=tmp_path / "c2")
    in_memory = Terrain.open(tmp_path / "dem.tif", memory_map=False, cache_dir=tmp_path / "cache")
    assert in_memory.in_memory and not small.in_memory
    for terrain in (mapped, small, in_memory, Terrain.synthetic(seed=2, size_m=60, cell_size=0.1)):
        drive_everything(terrain)
    after = signatures()
    new = {name: count - before.get(name, 0) for name, count in after.items() if count > before.get(name, 0)}
    assert not new, f"signatures the warm-up did not make (each a compile on a fresh install): {new}"
