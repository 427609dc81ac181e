"""A command sequence for ROS 2: a ``nav_msgs/msg/Path`` and a nav2 ``FollowWaypoints`` goal, as YAML.

ROS frames are ENU (REP 103: x east, y north, z up) like the world frame of docs/design.md §3.2, so
positions pass unchanged. Orientation differs: ROS measures yaw counterclockwise from east, the
compass heading clockwise from north, so ``yaw = 90° − heading``, and the orientation is the
quaternion of that yaw about z. The YAML is written here (numbers always with a decimal point, so
any YAML 1.1 or 1.2 reader takes them as floats), as ``ros2 topic pub`` and ``ros2 action
send_goal`` accept it.
"""
from __future__ import annotations

import json

import numpy as np

from ..errors import InputError
from .schema import CommandSequence


def enu_yaw_deg(heading_deg) -> np.ndarray:
    """ROS yaw (counterclockwise from east) of compass headings, in (−180, 180].

    Examples
    --------
    >>> enu_yaw_deg(np.array([0.0, 90.0, 180.0, 270.0, 350.0])).tolist()
    [90.0, 0.0, -90.0, 180.0, 100.0]
    """
    yaw = (90.0 - np.asarray(heading_deg, dtype=float)) % 360.0
    return np.where(yaw > 180.0, yaw - 360.0, yaw)


def quaternions(heading_deg) -> np.ndarray:
    """``(x, y, z, w)`` per heading: the rotation by the ENU yaw about z; ``w >= 0``. Shape (..., 4).

    Examples
    --------
    >>> quaternions(np.array([0.0, 90.0, 180.0])).round(6).tolist()
    [[0.0, 0.0, 0.707107, 0.707107], [0.0, 0.0, 0.0, 1.0], [0.0, 0.0, -0.707107, 0.707107]]
    """
    half = np.radians(enu_yaw_deg(heading_deg)) / 2.0
    zero = np.zeros_like(half)
    return np.stack([zero, zero, np.sin(half), np.cos(half)], axis=-1)


def stamps(t_s) -> tuple[np.ndarray, np.ndarray]:
    """``builtin_interfaces/Time`` ``(sec, nanosec)`` of times in seconds (nanosec in [0, 1e9)).

    Examples
    --------
    >>> [a.tolist() for a in stamps(np.array([0.0, 1.5, 2.9999999999]))]
    [[0, 1, 3], [0, 500000000, 0]]
    """
    ns = np.round(np.asarray(t_s, dtype=float) * 1e9).astype(np.int64)
    return ns // 1_000_000_000, ns % 1_000_000_000


def _num(value: float) -> str:
    text = f"{value:.9f}".rstrip("0")
    text = text + "0" if text.endswith(".") else text
    return "0.0" if text in ("-0.0", "0.0") else text


def _frame(frame_id: str) -> str:
    if not isinstance(frame_id, str) or not frame_id or len(frame_id) > 256 or not frame_id.isprintable():
        raise InputError(f"must be a printable frame name of 1 to 256 characters, got {frame_id!r}",
                         field="frame_id")
    return json.dumps(frame_id)  # a JSON string is a YAML double-quoted scalar


def _pose_stamped(indent: str, frame: str, sec: int, nanosec: int, x: float, y: float, q) -> list[str]:
    return [f"{indent}- header:", f"{indent}    stamp:", f"{indent}      sec: {sec}",
            f"{indent}      nanosec: {nanosec}", f"{indent}    frame_id: {frame}", f"{indent}  pose:",
            f"{indent}    position:", f"{indent}      x: {_num(x)}", f"{indent}      y: {_num(y)}",
            f"{indent}      z: 0.0", f"{indent}    orientation:", f"{indent}      x: {_num(q[0])}",
            f"{indent}      y: {_num(q[1])}", f"{indent}      z: {_num(q[2])}", f"{indent}      w: {_num(q[3])}"]


def _about(seq: CommandSequence) -> str:
    plan = f"plan {seq.plan_id} revision {seq.revision}, " if seq.plan_id is not None else ""
    return f"{plan}rover {seq.rover}; wits command sequence (docs/commands.md)"


def _poses(lines, frame, x, y, heading, t) -> None:
    q = quaternions(np.asarray(heading))
    sec, nanosec = stamps(np.asarray(t))
    for i in range(len(x)):
        lines += _pose_stamped("", frame, int(sec[i]), int(nanosec[i]), x[i], y[i], q[i])


def ros_path_yaml(seq: CommandSequence, frame_id: str = "map") -> str:
    """The sequence as a ``nav_msgs/msg/Path``: the start pose, then the end pose of every command (a turn's
    at the same place, turned), stamped with their times from the start (``t_s``).

    Examples
    --------
    >>> import numpy as np, wits, yaml
    >>> from wits.commands import sequence_for
    >>> flat = wits.Terrain.from_array(np.zeros((200, 200)), cell_size=0.1)
    >>> path = yaml.safe_load(ros_path_yaml(sequence_for(flat, "m2020", [(5, 5), (15, 5)], step=0.5)))
    >>> path["poses"][1]["pose"]["position"], path["poses"][1]["header"]["stamp"]
    ({'x': 15.0, 'y': 5.0, 'z': 0.0}, {'sec': 238, 'nanosec': 95238095})
    """
    frame = _frame(frame_id)
    poses = [seq.start] + [c.end for c in seq.commands]
    lines = [f"# nav_msgs/msg/Path: {_about(seq)}", "header:", "  stamp:", "    sec: 0", "    nanosec: 0",
             f"  frame_id: {frame}", "poses:"]
    _poses(lines, frame, [p.x for p in poses], [p.y for p in poses], [p.heading_deg for p in poses],
           [p.t_s for p in poses])
    return "\n".join(lines) + "\n"


def nav2_waypoints_yaml(seq: CommandSequence, frame_id: str = "map") -> str:
    """The sequence as the goal of nav2's ``FollowWaypoints`` action (``poses``: PoseStamped[]): every waypoint
    facing the leg that leaves it (where the turn in place ends), the last facing the way it was reached.
    Stamps are zero: nav2 then transforms each goal at the latest time, not at a time long past.

    Examples
    --------
    >>> import numpy as np, wits, yaml
    >>> from wits.commands import sequence_for
    >>> flat = wits.Terrain.from_array(np.zeros((200, 200)), cell_size=0.1)
    >>> goal = yaml.safe_load(nav2_waypoints_yaml(sequence_for(flat, "m2020", [(5, 5), (15, 5)], step=0.5)))
    >>> [p["pose"]["orientation"]["w"] for p in goal["poses"]]
    [1.0, 1.0]
    """
    frame = _frame(frame_id)
    poses = [c.start for c in seq.commands if c.kind == "drive"] + [seq.end]
    lines = [f"# nav2_msgs/action/FollowWaypoints goal: {_about(seq)}", "poses:"]
    _poses(lines, frame, [p.x for p in poses], [p.y for p in poses], [p.heading_deg for p in poses],
           [0.0] * len(poses))
    return "\n".join(lines) + "\n"


# format name -> (writer, media type); "json" is the sequence itself.
EXPORTS = {"ros_path": (ros_path_yaml, "application/yaml"), "nav2": (nav2_waypoints_yaml, "application/yaml")}
