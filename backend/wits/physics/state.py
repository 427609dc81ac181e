"""Reading and writing the rover's state in MuJoCo in the frames of docs/design.md §3.

The body-to-world rotation is ``R = Rz(90° − heading) · Ry(−pitch) · Rx(roll)`` (§3.6), so the body
x axis in the world is ``(cos p sin h, cos p cos h, sin p)``: heading = atan2(R₀₀, R₁₀),
pitch = asin(R₂₀), roll = atan2(R₂₁, R₂₂).
"""
from __future__ import annotations

import math

import mujoco
import numpy as np

from ..rover.geometry import WHEEL_NAMES

POSE_KEYS = ("x", "y", "z", "heading_deg", "roll_deg", "pitch_deg", "rocker_left_deg", "rocker_right_deg",
             "bogie_left_deg", "bogie_right_deg")


def rotation(heading_deg: float, pitch_deg: float, roll_deg: float) -> np.ndarray:
    """The body-to-world rotation of §3.6, a (3, 3) array.

    Examples
    --------
    >>> np.round(rotation(90.0, 0.0, 0.0) @ [1.0, 0.0, 0.0], 12).tolist()  # heading 90: forward is east
    [1.0, 0.0, 0.0]
    """
    a, p, r = math.radians(90.0 - heading_deg), math.radians(pitch_deg), math.radians(roll_deg)
    rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    ry = np.array([[math.cos(-p), 0, math.sin(-p)], [0, 1, 0], [-math.sin(-p), 0, math.cos(-p)]])
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    return rz @ ry @ rx


def angles(mat: np.ndarray) -> tuple[float, float, float]:
    """``(heading_deg, pitch_deg, roll_deg)`` of a body-to-world rotation (inverse of :func:`rotation`).

    Examples
    --------
    >>> [round(v, 9) for v in angles(rotation(250.0, 5.0, -3.0))]
    [250.0, 5.0, -3.0]
    """
    m = np.asarray(mat, dtype=float).reshape(3, 3)
    heading = math.degrees(math.atan2(m[0, 0], m[1, 0])) % 360.0
    pitch = math.degrees(math.asin(max(-1.0, min(1.0, m[2, 0]))))
    roll = math.degrees(math.atan2(m[2, 1], m[2, 2]))
    return heading, pitch, roll


def place(rm, x: float, y: float, z: float, heading_deg: float, pitch_deg: float = 0.0, roll_deg: float = 0.0):
    """Put the chassis at a world pose, every joint at 0 and every velocity at 0."""
    m, d = rm.model, rm.data
    mujoco.mj_resetData(m, d)
    qa, _ = rm.ids["free"]
    d.qpos[qa:qa + 3] = rm.to_local(x, y, z)
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, rotation(heading_deg, pitch_deg, roll_deg).ravel())
    d.qpos[qa + 3:qa + 7] = quat
    d.ctrl[:] = 0.0
    mujoco.mj_forward(m, d)


def read_pose(rm) -> dict[str, float]:
    """The rover's pose in the world frame and the joint angles of §3.6, in degrees."""
    d = rm.data
    qa, _ = rm.ids["free"]
    x, y, z = rm.to_world(*d.qpos[qa:qa + 3])
    heading, pitch, roll = angles(d.xmat[rm.ids["chassis"]])
    rl, rr = (math.degrees(d.qpos[a]) for a, _ in rm.ids["rocker"])
    bl, br = (math.degrees(d.qpos[a]) for a, _ in rm.ids["bogie"])
    return {"x": float(x), "y": float(y), "z": float(z), "heading_deg": heading, "roll_deg": roll,
            "pitch_deg": pitch, "rocker_left_deg": rl, "rocker_right_deg": rr, "bogie_left_deg": bl,
            "bogie_right_deg": br}


def wheel_centres(rm) -> np.ndarray:
    """World positions (6, 3) of the six wheel centres in the order of §3.7."""
    pos = rm.data.xpos[rm.ids["wheel_body"]]
    return np.column_stack(rm.to_world(pos[:, 0], pos[:, 1], pos[:, 2]))


def wheel_rates(rm) -> np.ndarray:
    """Spin rates [rad/s] of the six wheels, > 0 rolling forward."""
    return np.array([rm.data.qvel[v] for _, v in rm.ids["spin"]])


def wheel_ground_speeds(rm) -> np.ndarray:
    """Speed [m/s] of each wheel centre along the direction its wheel rolls (its frame's x axis)."""
    out = np.empty(len(WHEEL_NAMES))
    vel = np.empty(6)
    for i, b in enumerate(rm.ids["wheel_body"]):
        mujoco.mj_objectVelocity(rm.model, rm.data, mujoco.mjtObj.mjOBJ_BODY, b, vel, 0)
        # The wheel's spin turns its x axis about y; forward is y × world up, horizontal.
        axle = rm.data.xmat[b].reshape(3, 3)[:, 1]
        fwd = np.array([axle[1], -axle[0], 0.0])
        n = math.hypot(fwd[0], fwd[1])
        out[i] = float(vel[3:] @ fwd) / n if n > 0 else math.nan
    return out
