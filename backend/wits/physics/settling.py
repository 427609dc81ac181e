"""``settle``: drop the rover at a pose and let it come to rest on the terrain with its wheels held.

The drop starts from a guess that owes nothing to the pose solvers: the chassis tilted to the plane
fitted through the terrain under the six wheels, every joint at 0, the lowest wheel a few
centimetres above the field. The wheels' velocity servos hold them at rate 0 (a brake), so the rover
comes to rest where it landed; what it settles to is the physics' own answer (docs/physics.md).
"""
from __future__ import annotations

import math

import mujoco
import numpy as np

from ..errors import InputError
from . import controller as ctl
from .state import place, read_pose, rotation

DROP_M = 0.02          # gap under the lowest wheel at the start
MAX_S = 8.0            # simulated seconds allowed to come to rest
REST_RAD_S = 2e-4      # the rockers, the bogies and the chassis turn slower than this (rad/s) ...
REST_CREEP_MPS = 1e-3  # ... the chassis slower than this (MuJoCo's soft contacts let a braked rover creep) ...
REST_HOLD_S = 0.25     # ... for this long: at rest


def initial_pose(rm, x: float, y: float, heading_deg: float) -> tuple[float, float, float]:
    """``(z, pitch_deg, roll_deg)`` to drop from: the plane through the field under the wheels, lifted clear."""
    rover = rm.rover
    wheels = rover.wheel_positions()
    h = math.radians(heading_deg)
    fx, fy = math.sin(h), math.cos(h)           # body x in the world (§3.4)
    lx, ly = -math.cos(h), math.sin(h)          # body y (left)
    wx = x + wheels[:, 0] * fx + wheels[:, 1] * lx
    wy = y + wheels[:, 0] * fy + wheels[:, 1] * ly
    ground = rm.field_height(wx, wy)
    if not np.isfinite(ground).all():
        raise InputError(f"the rover at ({x:.2f}, {y:.2f}) is not on the model's terrain "
                         f"(its field spans {tuple(round(v, 2) for v in rm.extent)})", field="x")
    a = np.column_stack([np.ones(6), wheels[:, 0], wheels[:, 1]])
    _, s_fwd, s_left = np.linalg.lstsq(a, ground, rcond=None)[0]
    pitch, roll = math.degrees(math.atan(s_fwd)), math.degrees(math.atan(s_left))
    r = rotation(heading_deg, pitch, roll)
    offsets = wheels @ r.T                      # wheel centres relative to the origin, world axes
    tilt = math.acos(max(-1.0, min(1.0, r[2, 2])))
    # Clear the field under every wheel: its radius, the rim's reach on the tilt, the gap.
    need = ground - offsets[:, 2] + rover.wheel_radius / math.cos(tilt) + rover.wheel_width / 2 * math.sin(tilt)
    return float(need.max() + DROP_M), pitch, roll


def settle(model, x: float, y: float, heading_deg: float, *, max_s: float = MAX_S) -> dict[str, float]:
    """The pose the simulated rover comes to rest in at ``(x, y, heading_deg)``.

    Parameters
    ----------
    model : RoverModel
    x, y : float
        World position of the body origin (design.md §3.5).
    heading_deg : float
        Compass heading (§3.4).
    max_s : float
        Simulated time allowed to come to rest.

    Returns
    -------
    dict
        ``x, y, z, heading_deg`` where it came to rest (x, y move by millimetres as it lands),
        ``roll_deg, pitch_deg, rocker_left_deg, rocker_right_deg, bogie_left_deg, bogie_right_deg``
        in the signs of §3.6, ``settle_s`` the simulated time taken, ``at_rest`` whether it stopped.

    Examples
    --------
    >>> import numpy as np, wits
    >>> from wits.physics import RoverModel
    >>> t = wits.Terrain.from_array(np.zeros((40, 40)), cell_size=0.25)
    >>> p = settle(RoverModel(t, wits.rovers.get("m2020")), 5.0, 5.0, 30.0)
    >>> round(p["z"], 2), p["at_rest"]
    (0.89, True)
    """
    for name, v in (("x", x), ("y", y), ("heading_deg", heading_deg)):
        if not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(v):
            raise InputError(f"{name} must be a finite number, got {v!r}", field=name)
    z, pitch, roll = initial_pose(model, float(x), float(y), float(heading_deg))
    place(model, float(x), float(y), z, float(heading_deg), pitch, roll)
    at_rest, t = run_to_rest(model, max_s)
    pose = read_pose(model)
    pose["settle_s"], pose["at_rest"] = t, at_rest
    return pose


def run_to_rest(model, max_s: float) -> tuple[bool, float]:
    """Step with the wheels braked until every velocity stays small; ``(at_rest, seconds)``.

    The brake is the wheel-rate loop commanding rate 0 with its integral action: each wheel is held
    at the angle it had when the brake came on (a velocity servo alone would let it roll downhill
    at the rate its load torque over the servo's gain gives, ~2 mm/s on 15°).
    """
    m, d = model.model, model.data
    dt = m.opt.timestep
    nstep = max(1, int(round(0.02 / dt)))  # the controller's 50 Hz
    tick = nstep * dt
    hold = int(math.ceil(REST_HOLD_S / tick))
    quiet = 0
    ticks = int(math.ceil(max_s / tick))
    spin_q = [q for q, _ in model.ids["spin"]]
    act = model.ids["drive_act"]
    _, free = model.ids["free"]
    # The chassis' rotation and the linkage (the wheels' own spin and steering twist slowly in their
    # contacts and change no pose).
    turning = [free + 3, free + 4, free + 5] + [v for _, v in model.ids["rocker"] + model.ids["bogie"]]
    braked = d.qpos[spin_q].copy()
    bound = ctl.RATE_WINDUP
    for i in range(ticks):
        d.ctrl[act] = np.clip(-ctl.RATE_KI * (d.qpos[spin_q] - braked), -bound, bound)
        mujoco.mj_step(m, d, nstep=nstep)
        if np.abs(d.qvel[turning]).max() < REST_RAD_S and np.abs(d.qvel[free:free + 3]).max() < REST_CREEP_MPS:
            quiet += 1
            if quiet >= hold and (i + 1) * tick > 0.3:
                return True, (i + 1) * tick
        else:
            quiet = 0
    return False, ticks * tick
