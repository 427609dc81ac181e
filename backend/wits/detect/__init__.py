"""Automatic hazard detection from the DEM: per-cell measures, thresholds from the rover, suggestions."""
from typing import TYPE_CHECKING

from ..lazy import exports

__all__ = ["detect_hazards", "hazard_maps", "HazardMaps", "Suggestion", "Thresholds"]

# Imported on first use (wits.lazy): the solvers and their numba kernels only when needed.
__getattr__, __dir__ = exports(globals(), {
    "detect_hazards": ".hazards:detect_hazards",
    "hazard_maps": ".hazards:hazard_maps",
    "HazardMaps": ".hazards:HazardMaps",
    "Suggestion": ".suggest:Suggestion",
    "Thresholds": ".thresholds:Thresholds",
})

if TYPE_CHECKING:
    from .hazards import HazardMaps, detect_hazards, hazard_maps
    from .suggest import Suggestion
    from .thresholds import Thresholds
