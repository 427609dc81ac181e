"""Slip, calibrated: a slope-dependent slip model fitted from executed drives, and the predictions it
makes (the along-track shortfall, the position at each waypoint, its uncertainty ellipse).

Numerics only: telemetry and plans come in as columns (docs/telemetry.md, design.md §5.1).

>>> from wits.slip import SlipModel, fit_slip, measured_slip, predict_waypoints
"""
from .measured import commanded_speed, measured_slip, odometry, slope_along
from .model import NO_SLIP, SlipModel, binned, fit_slip
from .predict import DEFAULT_GROWTH, K95, growth_from_residuals, predict_waypoints

__all__ = ["DEFAULT_GROWTH", "K95", "NO_SLIP", "SlipModel", "binned", "commanded_speed", "fit_slip",
           "growth_from_residuals", "measured_slip", "odometry", "predict_waypoints", "slope_along"]
