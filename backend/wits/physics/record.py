"""The columns a simulated drive writes (loop.md section C), sampled while it runs.

Rates and slips are over the interval since the previous sample, not one step's values: the wheel's
turn over the interval gives its rate, its centre's displacement along the direction it rolls gives
its ground travel, and slip = 1 − travel / (turn · radius). Where the wheel turned less than
``MIN_ROLL_M`` over the interval (held, or a middle wheel hardly rolling in a turn) slip is NaN: no
ratio to speak of.
"""
from __future__ import annotations

import math

import numpy as np

from ..rover.geometry import WHEEL_NAMES
from .state import read_pose, wheel_centres

MIN_ROLL_M = 1e-4
POSE_COLUMNS = ("x", "y", "z", "heading_deg", "roll_deg", "pitch_deg", "rocker_left_deg", "rocker_right_deg",
                "bogie_left_deg", "bogie_right_deg")
RATE_COLUMNS = tuple(f"wheel_rate_{w}_deg_s" for w in WHEEL_NAMES)
SLIP_COLUMNS = tuple(f"slip_{w}" for w in WHEEL_NAMES)
COLUMNS = ("t_s",) + POSE_COLUMNS + RATE_COLUMNS + SLIP_COLUMNS


class Recorder:
    """Rows of telemetry, one per :meth:`sample`; :meth:`columns` gives the dict of section C.

    Examples
    --------
    >>> import numpy as np, wits
    >>> from wits.physics import RoverModel, settle
    >>> rm = RoverModel(wits.Terrain.from_array(np.zeros((40, 40)), cell_size=0.25), wits.rovers.get("m2020"))
    >>> _ = settle(rm, 5.0, 5.0, 0.0)
    >>> rec = Recorder(rm); rec.sample(0.0)
    >>> cols = rec.columns(); sorted(cols) == sorted(COLUMNS), cols["t_s"].tolist()
    (True, [0.0])
    """

    def __init__(self, model):
        self.model = model
        self.radius = model.rover.wheel_radius
        # Rows in a float64 table grown by doubling: a long drive's 10 Hz rows as Python lists of
        # floats would take ~4× the memory (500,000 rows: 116 MB here, ~0.5 GB as lists).
        self._table = np.empty((1024, len(COLUMNS)))
        self.n = 0
        self._last = None  # (t, spin angles, wheel centres)

    def spin_angles(self) -> np.ndarray:
        d = self.model.data
        return np.array([d.qpos[a] for a, _ in self.model.ids["spin"]])

    def sample(self, t: float) -> None:
        pose = read_pose(self.model)
        spin, centres = self.spin_angles(), wheel_centres(self.model)
        if self._last is None:
            rates, slips = np.zeros(6), np.full(6, np.nan)
        else:
            t0, spin0, centres0 = self._last
            turned = spin - spin0
            rates = np.degrees(turned) / (t - t0)
            forward = self._forward()
            travel = np.einsum("ij,ij->i", centres[:, :2] - centres0[:, :2], forward)
            roll = turned * self.radius
            with np.errstate(divide="ignore", invalid="ignore"):
                slips = np.where(np.abs(roll) >= MIN_ROLL_M, 1.0 - travel / roll, np.nan)
        self._last = (t, spin, centres)
        if self.n == len(self._table):
            self._table = np.concatenate([self._table, np.empty_like(self._table)])
        self._table[self.n] = [t, *(pose[k] for k in POSE_COLUMNS), *rates, *slips]
        self.n += 1

    @property
    def last(self) -> np.ndarray:
        """The latest row (in the order of :data:`COLUMNS`)."""
        return self._table[self.n - 1]

    def _forward(self) -> np.ndarray:
        """Horizontal unit direction (6, 2) each wheel rolls along: its axle (frame y) × world up."""
        d = self.model.data
        axles = d.xmat[self.model.ids["wheel_body"]].reshape(-1, 3, 3)[:, :, 1]
        fwd = np.column_stack([axles[:, 1], -axles[:, 0]])
        n = np.hypot(fwd[:, 0], fwd[:, 1])
        return fwd / np.where(n > 0, n, math.inf)[:, None]

    def columns(self) -> dict[str, np.ndarray]:
        table = self._table[:self.n]
        return {name: np.ascontiguousarray(table[:, i]) for i, name in enumerate(COLUMNS)}
