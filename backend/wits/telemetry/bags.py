"""Telemetry from a ROS 2 bag (rosbags, pure Python): ``nav_msgs/msg/Odometry`` for the pose and
``sensor_msgs/msg/JointState`` for the suspension and the wheels (docs/telemetry.md, "ROS 2 bags").

- One row per odometry message; ``t_s`` from its ``header.stamp`` (the bag's receive time when a
  topic's stamps are all zero), counted from the first odometry message.
- ``pose.pose.position`` gives x, y, z; the orientation quaternion (ENU, REP 103: yaw 0 = east,
  counterclockwise) gives ``heading_deg = 90° − yaw`` (docs/design.md §3.4), ``roll_deg = roll`` and
  ``pitch_deg = −pitch`` (§3.6: ROS pitch > 0 turns the nose down about the left axis).
- Joint states by name through a joint map (:data:`DEFAULT_JOINT_MAP`, or one given): positions (rad)
  to the rocker and bogie angles (deg), velocities (rad/s) to the wheel rates (deg/s), a ``-`` before
  the column when the joint turns the other way; each joint interpolated linearly onto the odometry
  times, NaN outside the span it was heard over (never extrapolated).

The bag is hostile input: its size is checked first, its kind is told by its first bytes (SQLite
``.db3`` or ``.mcap``), it is opened by rosbags from a temporary folder of its own, which is removed
after, and any failure of the reader is a 422 naming the file.
"""
from __future__ import annotations

import math
import tempfile
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..errors import InputError
from .columns import MAX_ROWS, WHEELS, Telemetry
from .mcap_check import check_mcap
from .text import MAX_BYTES

ODOMETRY_TOPIC, JOINT_TOPIC = "/odom", "/joint_states"
ODOMETRY_TYPE, JOINT_TYPE = "nav_msgs/msg/Odometry", "sensor_msgs/msg/JointState"
ANGLE_COLUMNS = ("rocker_left_deg", "rocker_right_deg", "bogie_left_deg", "bogie_right_deg")
RATE_COLUMNS = tuple(f"wheel_rate_{w}_deg_s" for w in WHEELS)
JOINT_COLUMNS = ANGLE_COLUMNS + RATE_COLUMNS
# The default names: the column's stem (rocker_left, wheel_left_front, ...), bare or with "_joint", each
# turning the way docs/design.md §3.6 counts (forward end up; a wheel rolling forward).
DEFAULT_JOINT_MAP = {f"{stem}{suffix}": column
                     for column in JOINT_COLUMNS
                     for stem in [column.removesuffix("_deg").removesuffix("_deg_s").replace("wheel_rate_", "wheel_")]
                     for suffix in ("", "_joint")}
SQLITE_MAGIC, MCAP_MAGIC = b"SQLite format 3\x00", b"\x89MCAP0\r\n"


def parse_joint_map(value: str | Mapping | None) -> dict[str, tuple[str, float]]:
    """A joint map as ``{joint name: (column, sign)}``, from ``"name=column,name2=-column2"`` or a mapping
    ``{name: "column" | "-column"}``; None gives :data:`DEFAULT_JOINT_MAP`.

    Examples
    --------
    >>> parse_joint_map("rocker_l=rocker_left_deg, drive_fr=-wheel_rate_right_front_deg_s")
    {'rocker_l': ('rocker_left_deg', 1.0), 'drive_fr': ('wheel_rate_right_front_deg_s', -1.0)}
    """
    if value is None:
        value = DEFAULT_JOINT_MAP
    if isinstance(value, str):
        pairs = {}
        for item in (p.strip() for p in value.split(",")):
            if not item:
                continue
            name, eq, column = item.partition("=")
            if not eq or not name.strip():
                raise InputError(f"{item!r} is not NAME=COLUMN", field="joint_map")
            pairs[name.strip()] = column.strip()
        value = pairs
    if not isinstance(value, Mapping) or not value:
        raise InputError("a joint map names at least one joint: {name: column}", field="joint_map")
    out = {}
    for name, column in value.items():
        if not isinstance(name, str) or not isinstance(column, str):
            raise InputError(f"joint {name!r}: a joint name maps to a column name", field="joint_map")
        sign = -1.0 if column.startswith("-") else 1.0
        column = column.removeprefix("-")
        if column not in JOINT_COLUMNS:
            raise InputError(f"joint {name!r}: {column!r} is not a joint column; one of {', '.join(JOINT_COLUMNS)}",
                             field="joint_map")
        out[name] = (column, sign)
    return out


def _stamp(header, received: int) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec) if header is not None else received


def _times(stamps: list[int], received: list[int]) -> np.ndarray:
    return np.asarray(received if not any(stamps) else stamps, dtype=np.int64)


def _connection(reader, topic: str, msgtype: str, field: str):
    found = [c for c in reader.connections if c.topic == topic]
    if not found:
        topics = ", ".join(sorted({c.topic for c in reader.connections})) or "none"
        raise InputError(f"the bag has no topic {topic!r} (its topics: {topics})", field=field)
    if any(c.msgtype != msgtype for c in found):
        raise InputError(f"the topic {topic!r} carries {found[0].msgtype}, not {msgtype}", field=field)
    return found


def _euler(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ZYX (yaw, pitch, roll) in degrees of unit quaternions ``q`` (n × 4, x y z w), REP 103 signs."""
    x, y, z, w = q.T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.degrees(yaw), np.degrees(pitch), np.degrees(roll)


def _messages(reader, typestore, odometry, joints, topics: tuple[str, str], joint_map: dict, max_rows: int):
    """One pass over both topics (an MCAP's chunks are inflated once): the odometry times (ns) and rows
    ``(x, y, z, qx, qy, qz, qw)``, and ``{joint: (times ns, values in its column's unit)}`` of the joints
    the map names."""
    odometry_topic, joint_topic = topics
    stamps, received, rows = [], [], []
    series: dict[str, tuple[list, list, list]] = {}
    count = 0
    for connection, when, raw in reader.messages(connections=odometry + (joints or [])):
        msg = typestore.deserialize_cdr(raw, connection.msgtype)
        if connection.topic == odometry_topic:
            if len(rows) == max_rows:
                raise InputError(f"{odometry_topic} has over {max_rows:,} messages", field="odometry_topic")
            p, o = msg.pose.pose.position, msg.pose.pose.orientation
            rows.append((p.x, p.y, p.z, o.x, o.y, o.z, o.w))
            stamps.append(_stamp(msg.header, when))
            received.append(when)
            continue
        count += 1
        if count > 4 * max_rows:
            raise InputError(f"{joint_topic} has over {4 * max_rows:,} messages", field="joint_topic")
        stamp = _stamp(msg.header, when)
        positions, velocities = msg.position.tolist(), msg.velocity.tolist()
        for k, name in enumerate(msg.name):
            mapped = joint_map.get(name)
            if mapped is None:
                continue
            column, sign = mapped
            source = velocities if column in RATE_COLUMNS else positions
            if k >= len(source) or not math.isfinite(source[k]):
                continue  # JointState may leave a value out (empty arrays) or unknown (NaN)
            joint_stamps, joint_received, values = series.setdefault(name, ([], [], []))
            joint_stamps.append(stamp)
            joint_received.append(when)
            values.append(sign * math.degrees(source[k]))
    if len(rows) < 2:
        raise InputError(f"{odometry_topic} has {len(rows)} message{'s' if len(rows) != 1 else ''}; a drive "
                         "needs two", field="odometry_topic")
    heard = {name: (_times(s, r), np.asarray(v)) for name, (s, r, v) in series.items()}
    return _times(stamps, received), np.asarray(rows, dtype=np.float64), heard


def _onto(t: np.ndarray, times: np.ndarray, values: np.ndarray, what: str) -> np.ndarray:
    steps = np.diff(times)
    if (steps <= 0).any():
        i = int(np.argmax(steps <= 0)) + 1
        raise InputError(f"{what}: time does not increase at its sample {i + 1}", field="joint_topic")
    out = np.interp(t, times, values)
    out[(t < times[0]) | (t > times[-1])] = np.nan  # heard over [first, last] only
    return out


def _storage_suffix(data: bytes) -> str:
    if data.startswith(SQLITE_MAGIC):
        return ".db3"
    if data.startswith(MCAP_MAGIC):
        return ".mcap"
    raise InputError("not a ROS 2 bag: neither a SQLite (.db3) nor an MCAP (.mcap) storage file", field="file")


def read_bag(data: bytes, *, odometry_topic: str = ODOMETRY_TOPIC, joint_topic: str | None = JOINT_TOPIC,
             joint_map: str | Mapping | None = None, max_bytes: int = MAX_BYTES,
             max_rows: int = MAX_ROWS) -> Telemetry:
    """Telemetry from the bytes of a ROS 2 bag's storage file (``.db3`` or ``.mcap``).

    ``joint_topic`` empty or None: odometry only. ``joint_map``: see :func:`parse_joint_map`; a map
    given replaces the default, and a joint it names that the topic never carries is refused.

    Examples
    --------
    >>> tel = read_bag(open("drive.db3", "rb").read(), joint_map="rocker_l=rocker_left_deg")  # doctest: +SKIP
    """
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    if len(data) > max_bytes:
        raise InputError(f"the bag is {len(data):,} bytes, over the limit of {max_bytes:,} bytes", field="file")
    suffix = _storage_suffix(bytes(data[:16]))
    if suffix == ".mcap":
        check_mcap(data)
    given = joint_map is not None
    joint_map = parse_joint_map(joint_map)
    typestore = get_typestore(Stores.ROS2_HUMBLE)  # Odometry and JointState are the same in every distribution
    with tempfile.TemporaryDirectory(prefix="wits-bag-") as folder:
        path = Path(folder) / f"telemetry{suffix}"
        path.write_bytes(data)
        try:
            with Reader(path) as reader:
                odometry = _connection(reader, odometry_topic, ODOMETRY_TYPE, "odometry_topic")
                joints = _connection(reader, joint_topic, JOINT_TYPE, "joint_topic") if joint_topic else None
                times, rows, heard = _messages(reader, typestore, odometry, joints, (odometry_topic, joint_topic),
                                               joint_map, max_rows)
        except InputError:
            raise
        except Exception as exc:  # a damaged or crafted file: whatever the reader trips on
            raise InputError(f"the bag cannot be read: {type(exc).__name__}: {str(exc)[:200]}", field="file") from None
    if given and joints:
        missing = [name for name in joint_map if name not in heard]
        if missing:
            raise InputError(f"{joint_topic} never carries the joint {missing[0]!r} of the joint map", field="joint_map")
    t_ns = times - times[0]
    t = t_ns / 1e9
    norm = np.linalg.norm(rows[:, 3:], axis=1)
    if not (norm > 1e-6).all() or not np.isfinite(norm).all():
        i = int(np.argmin(np.where(np.isfinite(norm), norm, 0.0)))
        raise InputError(f"the orientation is not a rotation (quaternion norm {norm[i]:g})",
                         field=f"{odometry_topic} message {i + 1}: orientation")
    yaw, pitch, roll = _euler(rows[:, 3:] / norm[:, None])
    columns = {"t_s": t, "x": rows[:, 0], "y": rows[:, 1], "z": rows[:, 2],
               "heading_deg": 90.0 - yaw, "roll_deg": roll, "pitch_deg": -pitch}
    for name, (joint_times, values) in heard.items():
        column = joint_map[name][0]
        if column in columns:
            raise InputError(f"two joints map to {column}", field="joint_map")
        columns[column] = _onto(t_ns, joint_times - times[0], values, f"{joint_topic} joint {name!r}")
    return Telemetry.from_columns(columns, where=lambda i: f"{odometry_topic} message {i + 1}", max_rows=max_rows)
