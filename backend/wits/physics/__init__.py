"""The rover that drives: a MuJoCo simulation of the rocker-bogie on the terrain (docs/physics.md).

Examples
--------
>>> import numpy as np, wits
>>> from wits.physics import RoverModel, settle
>>> t = wits.Terrain.from_array(np.zeros((40, 40)), cell_size=0.25)
>>> pose = settle(RoverModel(t, wits.rovers.get("m2020")), 5.0, 5.0, 0.0)
>>> abs(pose["pitch_deg"]) < 0.05 and abs(pose["roll_deg"]) < 0.05
True
"""
from typing import TYPE_CHECKING

from ..lazy import exports

__all__ = ["RoverModel", "settle", "drive"]

__getattr__, __dir__ = exports(globals(), {
    "RoverModel": ".model:RoverModel",
    "settle": ".settling:settle",
    "drive": ".driving:drive",
})

if TYPE_CHECKING:
    from .driving import drive
    from .model import RoverModel
    from .settling import settle
