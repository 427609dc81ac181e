"""Predicted against executed: where a drive went against where its plan said it would.

Numerics only (numpy, scipy): the telemetry and the plan come in as columns, so that the simulator, an
imported file and a test all compare the same way.

>>> from wits.residuals import compare, Schedule, project_onto_path
"""
from .compare import POSE_COLUMNS, RESIDUALS, Comparison, compare
from .schedule import Schedule
from .track import project_onto_path, wrap_deg

__all__ = ["Comparison", "POSE_COLUMNS", "RESIDUALS", "Schedule", "compare", "project_onto_path", "wrap_deg"]
