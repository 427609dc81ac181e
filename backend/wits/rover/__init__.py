"""Rocker-bogie rovers: geometry schema, presets and the pose solvers."""
from typing import TYPE_CHECKING

from ..lazy import exports

__all__ = ["PoseFlag", "RoverGeometry", "Poses", "solve_poses"]

# Imported on first use (wits.lazy): the solvers and their numba kernels only when needed.
__getattr__, __dir__ = exports(globals(), {
    "PoseFlag": ".flags:PoseFlag",
    "RoverGeometry": ".geometry:RoverGeometry",
    "Poses": ".poses:Poses",
    "solve_poses": ".poses:solve_poses",
})

if TYPE_CHECKING:
    from .flags import PoseFlag
    from .geometry import RoverGeometry
    from .poses import Poses, solve_poses
