"""Automatic hazard detection from the DEM: per-cell measures, thresholds from the rover, suggestions."""
from .hazards import HazardMaps, detect_hazards, hazard_maps
from .suggest import Suggestion
from .thresholds import Thresholds

__all__ = ["detect_hazards", "hazard_maps", "HazardMaps", "Suggestion", "Thresholds"]
