"""wits — Web Interface for Telescience: plan rover drives on real terrain.

The public names below are imported on first use (:mod:`wits.lazy`): ``import wits`` loads
neither numba, scipy, rasterio nor the HTTP client until something needs them.

Examples
--------
>>> import wits
>>> terrain = wits.Terrain.synthetic(seed=1, size_m=30.0, cell_size=0.1)
>>> rover = wits.rovers.get("m2020")
>>> result = wits.simulate(terrain, rover, waypoints=[(5, 5), (25, 20)],
...                        hazards=[wits.Hazard(x=15, y=12, radius=1.0)])
>>> sorted({c for _, _, c in result.segments}) <= ["collision", "risky", "safe"]
True
"""
from typing import TYPE_CHECKING

from .errors import GeometryError, InputError, TerrainError, WitsError
from .lazy import exports
from .version import __version__

__all__ = ["Terrain", "rovers", "solve_poses", "Poses", "PoseFlag", "simulate", "Hazard", "SimulationResult",
           "repair_route", "RepairResult",
           "detect_hazards", "Suggestion",
           "WitsError", "InputError", "GeometryError", "TerrainError", "Client", "__version__"]

__getattr__, __dir__ = exports(globals(), {
    "rovers": ".rovers",
    "PoseFlag": ".rover.flags:PoseFlag", "Poses": ".rover.poses:Poses", "solve_poses": ".rover.poses:solve_poses",
    "Terrain": ".terrain.grid:Terrain",
    "Hazard": ".traverse.hazards:Hazard", "SimulationResult": ".traverse.result:SimulationResult",
    "simulate": ".traverse.drive:simulate",
    "RepairResult": ".route.repair:RepairResult", "repair_route": ".route.repair:repair_route",
    "Suggestion": ".detect.suggest:Suggestion", "detect_hazards": ".detect.hazards:detect_hazards",
    "Client": ".client.core:Client",
})

if TYPE_CHECKING:
    from . import rovers
    from .client.core import Client
    from .detect.hazards import detect_hazards
    from .detect.suggest import Suggestion
    from .rover.flags import PoseFlag
    from .rover.poses import Poses, solve_poses
    from .route.repair import RepairResult, repair_route
    from .terrain.grid import Terrain
    from .traverse.hazards import Hazard
    from .traverse.result import SimulationResult
    from .traverse.drive import simulate
