"""Compile (or load from numba's cache) the solvers before the first user needs them.

The numba kernels (poses, hazard margins, height sampling, hillshade, hazard detection) are compiled on
first use: about a minute on a cold cache, a second from the cache. ``make setup`` runs :func:`warm_up`
once, so a fresh clone's cache is filled before its first ``make run``; a server runs it again at start
(loading from the cache) and answers ``/api/health`` with ``starting`` until it is done, so the first
request after ``ok`` never waits for the compiler. That holds for every terrain because each kernel is
handed one kind of array whatever the terrain's storage (read-only views, ``terrain.sampling.read_only``;
the detection kernels' signatures given): a memory-mapped DEM would otherwise be a compile of its own.
"""
from __future__ import annotations

import numpy as np


def warm_up(threads: bool = True) -> None:
    """Run every compiled kernel once on a tiny terrain: a simulation in each solver mode with a hazard,
    height queries, the hillshade, and a hazard detection.

    Parameters
    ----------
    threads : bool
        ``False`` leaves out the one kernel that runs on numba's thread pool (the hillshade): loading it
        starts the pool, and GNU OpenMP's pool does not survive a fork. For a process that forks workers
        after its warm-up (the tests' fork server); they load the hillshade themselves.

    Examples
    --------
    >>> warm_up()
    """
    from .detect import detect_hazards
    from .terrain.grid import Terrain
    from .traverse import Hazard, simulate

    yy, xx = np.mgrid[0:60, 0:60]
    bumpy = Terrain.from_array(0.05 * np.sin(xx / 3.0) * np.cos(yy / 4.0), cell_size=0.5)
    for mode in ("small_angle", "exact"):
        simulate(bumpy, "m2020", [(8, 8), (20, 8), (20, 20)], [Hazard(x=14, y=10, radius=0.5)], step=0.5, mode=mode)
    bumpy.height(np.array([3.0, 4.5]), np.array([5.0, 6.5]))
    bumpy.height(3.0, 4.0)
    if threads:
        bumpy.overhead_image()
    detect_hazards(bumpy, "m2020")


def settle() -> None:
    """After the start-up work: move every object made so far (the modules, compiled kernels, caches
    of imports) out of the garbage collector's reach, so its full collections scan only what requests
    make. Measured under the 50-user load: full collections of ~190 ms, each one the slowest requests
    of its moment, before; see docs/service.md.

    Examples
    --------
    >>> settle()
    """
    import gc

    gc.collect()
    gc.freeze()
