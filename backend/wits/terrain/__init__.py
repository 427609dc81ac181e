"""Terrain models: height grids in a metric world frame, and their sampling."""
from typing import TYPE_CHECKING

from ..lazy import exports

__all__ = ["Terrain", "export"]

# Imported on first use (wits.lazy): the solvers and their numba kernels only when needed.
__getattr__, __dir__ = exports(globals(), {
    "Terrain": ".grid:Terrain",
    "export": ".export",
})

if TYPE_CHECKING:
    from . import export
    from .grid import Terrain
