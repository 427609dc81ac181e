"""ROS 2 bags written with rosbags' own writer for the telemetry tests: ``nav_msgs/msg/Odometry`` and
``sensor_msgs/msg/JointState`` messages of known values, as the storage file's bytes (.db3 or .mcap)."""
from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

STORE = get_typestore(Stores.ROS2_HUMBLE)
T = STORE.types
ODOMETRY, JOINTS = "nav_msgs/msg/Odometry", "sensor_msgs/msg/JointState"


def quaternion(yaw_deg: float = 0.0, pitch_deg: float = 0.0, roll_deg: float = 0.0) -> tuple[float, float, float, float]:
    """(x, y, z, w) of Rz(yaw) · Ry(pitch) · Rx(roll), the ROS angles (REP 103), by the product of the
    three axis rotations (not by the reader's formulas)."""
    def axis(k: int, deg: float) -> np.ndarray:
        q = np.zeros(4)
        q[k], q[3] = math.sin(math.radians(deg) / 2), math.cos(math.radians(deg) / 2)
        return q

    def mul(a, b):
        ax, ay, az, aw = a
        bx, by, bz, bw = b
        return np.array([aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                         aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz])

    return tuple(mul(mul(axis(2, yaw_deg), axis(1, pitch_deg)), axis(0, roll_deg)).tolist())


def rotate(q, v) -> np.ndarray:
    """The vector ``v`` turned by the unit quaternion ``q`` (x, y, z, w): body axes in the world."""
    x, y, z, w = q
    u = np.array([x, y, z])
    v = np.asarray(v, dtype=float)
    return 2 * u.dot(v) * u + (w * w - u.dot(u)) * v + 2 * w * np.cross(u, v)


def _stamp(t_ns: int):
    return T["builtin_interfaces/msg/Time"](sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)


def odometry(t_ns: int, x: float, y: float, z: float, q) -> object:
    Header, Pose = T["std_msgs/msg/Header"], T["geometry_msgs/msg/Pose"]
    pose = T["geometry_msgs/msg/PoseWithCovariance"](
        pose=Pose(position=T["geometry_msgs/msg/Point"](x=x, y=y, z=z),
                  orientation=T["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3])),
        covariance=np.zeros(36))
    twist = T["geometry_msgs/msg/TwistWithCovariance"](
        twist=T["geometry_msgs/msg/Twist"](linear=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
                                           angular=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)),
        covariance=np.zeros(36))
    return T[ODOMETRY](header=Header(stamp=_stamp(t_ns), frame_id="odom"), child_frame_id="base_link",
                       pose=pose, twist=twist)


def joint_state(t_ns: int, names, positions, velocities) -> object:
    return T[JOINTS](header=T["std_msgs/msg/Header"](stamp=_stamp(t_ns), frame_id=""), name=list(names),
                     position=np.asarray(positions, dtype=np.float64),
                     velocity=np.asarray(velocities, dtype=np.float64), effort=np.zeros(0))


def write_bag(messages: dict[str, list[tuple[int, object]]], storage: str = "db3") -> bytes:
    """The storage file of a bag holding ``{topic: [(t_ns, message), ...]}`` (types from the messages)."""
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "bag"
        with Writer(path, version=9, storage_plugin=plugin) as writer:
            for topic, items in messages.items():
                msgtype = type(items[0][1]).__msgtype__
                connection = writer.add_connection(topic, msgtype, typestore=STORE)
                for t_ns, msg in items:
                    writer.write(connection, t_ns, STORE.serialize_cdr(msg, msgtype))
        (storage_file,) = [p for p in path.iterdir() if p.suffix in (".db3", ".mcap")]
        return storage_file.read_bytes()
