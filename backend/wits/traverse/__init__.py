"""Drives: path sampling, hazard margins, the WITS classification and the simulation."""
from typing import TYPE_CHECKING

from ..lazy import exports

__all__ = ["Hazard", "HazardIndex", "PathSamples", "sample_path", "SimulationResult", "classify", "simulate", "merge_spans"]

# Imported on first use (wits.lazy): the solvers and their numba kernels only when needed.
__getattr__, __dir__ = exports(globals(), {
    "Hazard": ".hazards:Hazard",
    "HazardIndex": ".hazards:HazardIndex",
    "PathSamples": ".path:PathSamples",
    "sample_path": ".path:sample_path",
    "SimulationResult": ".result:SimulationResult",
    "classify": ".result:classify",
    "simulate": ".drive:simulate",
    "merge_spans": ".spans:merge_spans",
})

if TYPE_CHECKING:
    from .hazards import Hazard, HazardIndex
    from .path import PathSamples, sample_path
    from .result import SimulationResult, classify
    from .drive import simulate
    from .spans import merge_spans
