"""Command sequences: a plan's route as rover commands (docs/commands.md).

Per leg a turn in place to the leg's heading and a straight drive, each with its predicted poses,
its duration and its checks (:func:`sequence_for`, :func:`build_sequence`); exports for ROS 2
(:func:`ros_path_yaml`, :func:`nav2_waypoints_yaml`). Numerics only: no plans, HTTP or SQL.
"""
from typing import TYPE_CHECKING

from ..lazy import exports

__all__ = ["CommandSequence", "TurnCommand", "DriveCommand", "Pose", "Check", "Totals", "build_sequence",
           "sequence_for", "nominal_rates", "ros_path_yaml", "nav2_waypoints_yaml", "EXPORTS"]

# Imported on first use (wits.lazy): reading a sequence (the client) needs only the models.
__getattr__, __dir__ = exports(globals(), {
    "CommandSequence": ".schema:CommandSequence",
    "TurnCommand": ".schema:TurnCommand",
    "DriveCommand": ".schema:DriveCommand",
    "Pose": ".schema:Pose",
    "Check": ".schema:Check",
    "Totals": ".schema:Totals",
    "build_sequence": ".build:build_sequence",
    "sequence_for": ".build:sequence_for",
    "nominal_rates": ".build:nominal_rates",
    "ros_path_yaml": ".ros:ros_path_yaml",
    "nav2_waypoints_yaml": ".ros:nav2_waypoints_yaml",
    "EXPORTS": ".ros:EXPORTS",
})

if TYPE_CHECKING:
    from .schema import Check, CommandSequence, DriveCommand, Pose, Totals, TurnCommand
    from .build import build_sequence, nominal_rates, sequence_for
    from .ros import EXPORTS, nav2_waypoints_yaml, ros_path_yaml
