"""``drive``: the simulated rover executes a list of primitive commands and returns its telemetry.

A command is executed as a rover executes it (docs/physics.md): a turn in place until the measured
heading (the IMU's) has turned by ``angle_deg``; a straight drive until the wheels' odometry (their
turn times their radius, averaged over the six) reaches ``distance_m``. The ground travelled then
falls short of the odometry by the wheels' slip, as on Mars.
"""
from __future__ import annotations

import math
import time

import mujoco
import numpy as np

from ..errors import Cancelled, InputError
from ..rover.geometry import WHEEL_NAMES
from . import controller as ctl
from .commands import checked
from .record import Recorder
from .settling import settle
from .state import read_pose

CONTROL_DT_S = 0.02      # the controller runs at 50 Hz (MSL's mobility loop: 8 Hz; faster costs little here)
BRAKE_S = 0.5            # held still after the last command, so the last row is at rest
PROGRESS_EVERY_S = 0.25  # wall-clock seconds between progress calls ...
CANCEL_EVERY_S = 0.1     # ... and between cancel checks


class _Run:
    """One drive's stepping: the controls, the clock, the samples, progress and cancel."""

    def __init__(self, model, rate_hz, progress, cancelled, total_s):
        self.m, self.d, self.rm = model.model, model.data, model
        dt = self.m.opt.timestep
        self.nstep = max(1, int(round(min(CONTROL_DT_S, 1.0 / rate_hz) / dt)))
        self.tick = self.nstep * dt
        self.rate_hz, self.t, self.next_sample = rate_hz, 0.0, 0.0
        self.rec = Recorder(model)
        self.progress, self.cancelled = progress, cancelled
        self.total_s, self.done_s = max(total_s, 1e-9), 0.0
        self.wall_progress = self.wall_cancel = time.monotonic()
        rover = model.rover
        self.wheels = rover.wheel_positions()
        self.corners = np.array([w in model.ids["steer_act"] for w in WHEEL_NAMES])
        self.radius = rover.wheel_radius
        self.half_track = float(np.abs(self.wheels[:, 1]).max())
        self.steer = np.zeros(6)
        self.target = np.zeros(6)       # commanded wheel rates [rad/s]
        self.integral = np.zeros(6)     # the rate loop's integral of the rate error [rad]
        self.spin_dofs = [v for _, v in model.ids["spin"]]
        # Off the field once a wheel could be: the farthest wheel's reach and its radius.
        self.reach = float(np.hypot(self.wheels[:, 0], self.wheels[:, 1]).max() + self.radius)
        self.sample()

    # -- the clock ----------------------------------------------------------
    def sample(self):
        self.rec.sample(self.t)
        self.next_sample += 1.0 / self.rate_hz
        x, y = self.rec.last[1:3]
        x0, y0, x1, y1 = self.rm.extent
        reach = self.reach
        if not (x0 + reach <= x <= x1 - reach and y0 + reach <= y <= y1 - reach):
            raise InputError(f"the rover left the terrain it was modelled on at t={self.t:.1f} s, (x, y) = "
                             f"({x:.2f}, {y:.2f}); the model's field spans {tuple(round(v, 2) for v in self.rm.extent)}: "
                             "give RoverModel an `around` box that holds the whole route", field="around")

    def step(self, nominal_s: float = 0.0):
        """One control period; ``nominal_s`` of the drive's nominal duration counted as done."""
        error = self.target - self.d.qvel[self.spin_dofs]
        bound = ctl.RATE_WINDUP / ctl.RATE_KI
        self.integral = np.clip(self.integral + error * self.tick, -bound, bound)
        self.d.ctrl[self.rm.ids["drive_act"]] = self.target + ctl.RATE_KI * self.integral
        mujoco.mj_step(self.m, self.d, nstep=self.nstep)
        self.t += self.tick
        self.done_s += nominal_s
        if self.t + 1e-9 >= self.next_sample:
            self.sample()
        now = time.monotonic()
        if self.cancelled is not None and now - self.wall_cancel >= CANCEL_EVERY_S:
            self.wall_cancel = now
            if self.cancelled():
                raise Cancelled("the drive was cancelled", field="cancelled")
        if self.progress is not None and now - self.wall_progress >= PROGRESS_EVERY_S:
            self.wall_progress = now
            self.progress(min(self.done_s / self.total_s, 0.999))

    # -- the actuators ------------------------------------------------------
    def set_wheels(self, speeds: np.ndarray):
        """Command the wheels' ground speeds [m/s] (the rate loop in :meth:`step` tracks them)."""
        self.target = np.asarray(speeds, dtype=float) / self.radius

    def set_steer(self):
        for i, name in enumerate(WHEEL_NAMES):
            if self.corners[i]:
                self.d.ctrl[self.rm.ids["steer_act"][name]] = self.steer[i]

    def steer_to(self, goal: np.ndarray):
        """Stop the wheels and slew the corner steering to ``goal`` (rad)."""
        self.set_wheels(np.zeros(6))
        while np.abs(goal - self.steer).max() > 1e-9:
            self.steer = ctl.steer_towards(self.steer, goal, self.tick)
            self.set_steer()
            self.step()
        for _ in range(int(math.ceil(0.2 / self.tick))):  # the actuators catch up with their goal
            self.step()

    def heading(self) -> float:
        return read_pose(self.rm)["heading_deg"]

    def spin(self) -> np.ndarray:
        return np.array([self.d.qpos[a] for a, _ in self.rm.ids["spin"]])

    # -- the commands -------------------------------------------------------
    def turn(self, angle_deg: float, rate_deg_s: float, nominal_s: float):
        self.steer_to(ctl.turn_steering(self.wheels, self.corners))
        turned, last = 0.0, self.heading()
        limit = self.t + 3.0 * nominal_s + 30.0   # a turn that cannot finish (wedged) is given up
        while abs(angle_deg - turned) > ctl.TURN_DONE_DEG and self.t < limit:
            yaw = ctl.turn_yaw(angle_deg - turned, rate_deg_s)
            self.set_wheels(ctl.wheel_speeds(self.wheels, self.steer, 0.0, yaw))
            # The part of the turn this period makes, of the turn's nominal duration.
            self.step(nominal_s * self.tick * abs(math.degrees(yaw)) / max(abs(angle_deg), 1e-9))
            h = self.heading()
            turned += ctl.wrap180(h - last)
            last = h
        self.steer_to(np.zeros(6))

    def straight(self, distance_m: float, speed_mps: float, nominal_s: float):
        if np.abs(self.steer).max() > 0:
            self.steer_to(np.zeros(6))
        goal = self.heading()
        spin0 = self.spin()
        sign = 1.0 if distance_m >= 0 else -1.0
        v = sign * speed_mps
        limit = self.t + 3.0 * nominal_s + 30.0   # wheels that cannot turn (torque-limited, wedged): given up
        while self.t < limit:
            odometry = float(np.mean(self.spin() - spin0)) * self.radius
            left = abs(distance_m) - sign * odometry
            if left <= 0.0:
                break
            # The last period runs slower so that the odometry lands on the distance.
            step_v = v if left >= speed_mps * self.tick else sign * left / self.tick
            yaw = ctl.hold_yaw(ctl.wrap180(goal - self.heading()), step_v, self.half_track)
            self.set_wheels(ctl.wheel_speeds(self.wheels, self.steer, step_v, yaw))
            self.step(nominal_s * self.tick * abs(step_v) / max(abs(distance_m), 1e-12))
        self.set_wheels(np.zeros(6))

    def brake(self, seconds: float):
        self.set_wheels(np.zeros(6))
        for _ in range(int(math.ceil(seconds / self.tick))):
            self.step()
        if self.rec.last[0] < self.t - 1e-9:
            self.sample()


def drive(model, start, commands, rate_hz: float = 10.0, progress=None, cancelled=None) -> dict[str, np.ndarray]:
    """Simulate the rover executing ``commands`` from ``start``; its telemetry (loop.md section C).

    Parameters
    ----------
    model : RoverModel
    start : (x, y, heading_deg)
        Where the rover stands (it is settled there first; t = 0 is then).
    commands : list of dict
        ``{"kind": "turn", "angle_deg", "rate_deg_s"}`` (> 0 clockwise, §3.4) or
        ``{"kind": "drive", "distance_m", "speed_mps"}``; a missing rate or speed is the rover's
        ``turn_rate_deg_s`` / ``drive_speed_mps``.
    rate_hz : float
        Telemetry rows per simulated second (at least 10).
    progress : callable(fraction), optional
        Called at least every second of wall time.
    cancelled : callable() -> bool, optional
        Asked every 0.1 s of wall time; True raises :class:`wits.errors.Cancelled`.

    Returns
    -------
    dict of str to numpy.ndarray
        ``t_s, x, y, z, heading_deg, roll_deg, pitch_deg, rocker_*_deg, bogie_*_deg,
        wheel_rate_<wheel>_deg_s, slip_<wheel>``, float64, one row per sample.

    Examples
    --------
    >>> import numpy as np, wits
    >>> from wits.physics import RoverModel
    >>> rm = RoverModel(wits.Terrain.from_array(np.zeros((60, 60)), cell_size=0.25), wits.rovers.get("m2020"))
    >>> cols = drive(rm, (7.5, 5.0, 0.0), [{"kind": "drive", "distance_m": 0.5, "speed_mps": 0.1}])
    >>> round(float(cols["y"][-1] - cols["y"][0]), 2), float(cols["t_s"][1])
    (0.5, 0.1)
    """
    if not (isinstance(rate_hz, (int, float)) and math.isfinite(rate_hz) and rate_hz >= 10.0):
        raise InputError(f"rate_hz must be at least 10, got {rate_hz!r}", field="rate_hz")
    try:
        x, y, heading = (float(v) for v in start)
    except (TypeError, ValueError):
        raise InputError(f"start must be (x, y, heading_deg), got {start!r}", field="start") from None
    plan = checked(commands, model.rover)
    settle(model, x, y, heading)
    run = _Run(model, rate_hz, progress, cancelled, sum(c["duration_s"] for c in plan))
    for c in plan:
        if c["kind"] == "turn":
            run.turn(c["angle_deg"], c["rate_deg_s"], c["duration_s"])
        else:
            run.straight(c["distance_m"], c["speed_mps"], c["duration_s"])
    run.brake(BRAKE_S)
    if progress is not None:
        progress(1.0)
    return run.rec.columns()
