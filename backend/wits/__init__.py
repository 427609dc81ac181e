"""wits — Web Interface for Telescience: plan rover drives on real terrain.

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
from . import rovers
from .errors import GeometryError, InputError, TerrainError, WitsError
from .rover import PoseFlag, Poses, solve_poses
from .terrain import Terrain
from .traverse import Hazard, SimulationResult, simulate
from .route import RepairResult, repair_route
from .detect import Suggestion, detect_hazards
from .client import Client  # after the numerics: the client reuses their models

from .version import __version__  # noqa: E402

__all__ = ["Terrain", "rovers", "solve_poses", "Poses", "PoseFlag", "simulate", "Hazard", "SimulationResult",
           "repair_route", "RepairResult",
           "detect_hazards", "Suggestion",
           "WitsError", "InputError", "GeometryError", "TerrainError", "Client", "__version__"]
