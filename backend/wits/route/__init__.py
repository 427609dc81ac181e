"""Route repair: a safe, within-limits path between a plan's start and goal (docs/route.md)."""
from typing import TYPE_CHECKING

from ..lazy import exports

__all__ = ["RepairResult", "repair_route"]

# Imported on first use (wits.lazy): the solvers and their numba kernels only when needed.
__getattr__, __dir__ = exports(globals(), {
    "RepairResult": ".repair:RepairResult",
    "repair_route": ".repair:repair_route",
})

if TYPE_CHECKING:
    from .repair import RepairResult, repair_route
