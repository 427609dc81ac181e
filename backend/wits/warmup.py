"""Compile (or load from numba's cache) the solvers before the first user needs them.

The pose kernels are compiled on first use: about 12 s on a cold cache, a few hundred
milliseconds from the cache. A server calls :func:`warm_up` in the background at start, so the
first plan someone opens does not wait for the compiler.
"""
from __future__ import annotations

import numpy as np


def warm_up() -> None:
    """Run one tiny simulation in each solver mode, with a hazard, on a flat terrain.

    Examples
    --------
    >>> warm_up()
    """
    from .terrain.grid import Terrain
    from .traverse import Hazard, simulate

    flat = Terrain.from_array(np.zeros((60, 60)), cell_size=0.5)
    for mode in ("small_angle", "exact"):
        simulate(flat, "m2020", [(8, 8), (20, 8), (20, 20)], [Hazard(x=14, y=10, radius=0.5)], step=0.5, mode=mode)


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


def warm_up_and_settle() -> None:
    """:func:`warm_up`, then :func:`settle` (a server's start-up thread)."""
    warm_up()
    settle()
