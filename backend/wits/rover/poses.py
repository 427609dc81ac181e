"""``wits.solve_poses``: vectorised rocker-bogie poses on a terrain."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from ..errors import InputError
from ..terrain.grid import Terrain
from ..terrain.sampling import read_only
from ..validation import coordinates, finite_array
from .exact import solve_exact
from .flags import BOGIE, CLEARANCE, OFF_TERRAIN, ROCKER, TILT, UNREACHABLE, VIOLATIONS, WHEEL_STEP, PoseFlag
from .geometry import RoverGeometry
from .linkage import belly_spacing, belly_window, pack
from .small_angle import solve_small_angle

MODES = ("small_angle", "exact")


@dataclass(frozen=True, eq=False)
class Poses:
    """Column arrays of solved poses (degrees, metres; docs/design.md §3 signs).

    ``wheel_z`` holds the six axle-centre heights in the wheel order of
    docs/design.md §3; ``wheel_step_m`` the largest height difference between the
    terrain under any axle and a point within one wheel radius of it; ``flags`` a :class:`PoseFlag` bit mask. Poses
    flagged ``off_terrain`` or ``unreachable`` carry NaN, never numbers.
    """

    x: np.ndarray
    y: np.ndarray
    heading_deg: np.ndarray
    z: np.ndarray
    pitch_deg: np.ndarray
    roll_deg: np.ndarray
    tilt_deg: np.ndarray
    rocker_left_deg: np.ndarray
    rocker_right_deg: np.ndarray
    bogie_left_deg: np.ndarray
    bogie_right_deg: np.ndarray
    clearance_m: np.ndarray
    wheel_step_m: np.ndarray
    wheel_z: np.ndarray
    flags: np.ndarray

    def __len__(self) -> int:
        return self.x.size

    def _has(self, bit: int) -> np.ndarray:
        return (self.flags & bit) != 0

    @property
    def off_terrain(self) -> np.ndarray:
        return self._has(OFF_TERRAIN)

    @property
    def unreachable(self) -> np.ndarray:
        return self._has(UNREACHABLE)

    @property
    def tilt_exceeded(self) -> np.ndarray:
        return self._has(TILT)

    @property
    def rocker_exceeded(self) -> np.ndarray:
        return self._has(ROCKER)

    @property
    def bogie_exceeded(self) -> np.ndarray:
        return self._has(BOGIE)

    @property
    def clearance_low(self) -> np.ndarray:
        return self._has(CLEARANCE)

    @property
    def wheel_step_exceeded(self) -> np.ndarray:
        return self._has(WHEEL_STEP)

    @property
    def violation(self) -> np.ndarray:
        """A limit is exceeded, or there is no pose at all."""
        return self.flags != 0

    def flag_names(self, i: int) -> list[str]:
        """Names of the flags raised at pose ``i``."""
        return PoseFlag(int(self.flags.ravel()[i])).names()

    def columns(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


CHUNK = 262_144  # poses per crop of a memory-mapped DEM


def _reach(rover: RoverGeometry) -> float:
    """Farthest wheel contact or body corner from the body origin, horizontally."""
    fx0, fx1, fy = rover.footprint()
    b = rover.body
    return float(np.hypot(max(abs(fx0), abs(fx1), abs(b.x_min), abs(b.x_max)), max(fy, b.y_half)))


def kernel_args(terrain, rover, k, xs, ys, hs) -> tuple:
    """The input arguments of the pose kernels for ``rover`` (packed as ``k``) on ``terrain``.

    ``hs`` are headings in radians; the outputs ``(out, wheel_z, flags)``
    follow these. ``benchmarks/bench_core.py`` hands the same tuple to the C
    loop of :mod:`wits.rover.c_loop`.
    """
    cell = min(terrain.resolution)
    zmax = terrain.local_max(belly_window(belly_spacing(rover), cell))
    # Steps within one wheel radius; on a DEM coarser than that, the change to
    # the next cell scaled down to one radius (all a coarse grid can tell).
    relief = terrain.local_relief(2 * math.ceil(rover.wheel_radius / cell) + 1,
                                  scale=min(1.0, rover.wheel_radius / cell))
    grids = (read_only(a) for a in (terrain.z, zmax, relief))  # one signature for every terrain
    return (*grids, terrain.origin[0], terrain.origin[1], *terrain.resolution, xs, ys, hs,
            k.geometry, k.belly_x, k.belly_y, k.belly_z, k.limits)


def _solve(kernel, terrain, rover, k, xs, ys, hs, block, wheel_z, flags):
    kernel(*kernel_args(terrain, rover, k, xs, ys, hs), block, wheel_z, flags)


def solve_poses(terrain: Terrain, rover: RoverGeometry, x, y, heading_deg, mode: str = "exact") -> Poses:
    """Solve the rover's pose at every (x, y, heading).

    Parameters
    ----------
    terrain : Terrain
    rover : RoverGeometry
        e.g. ``wits.rovers.get("m2020")``.
    x, y : array_like
        Body-origin position (midpoint of the rocker pivots), world metres.
    heading_deg : array_like
        Compass heading, degrees clockwise from north. Broadcast with x, y.
    mode : {"small_angle", "exact"}
        The seed's small-tilt chain, or the exact contact solve.

    Returns
    -------
    Poses
        Arrays shaped like the broadcast inputs (``wheel_z`` adds a last axis of 6).

    Examples
    --------
    >>> import numpy as np, wits
    >>> t = wits.Terrain.from_array(np.zeros((100, 100)), cell_size=0.1)
    >>> p = wits.solve_poses(t, wits.rovers.get("m2020"), 5.0, 5.0, 90.0)
    >>> round(float(p.pitch_deg), 9), round(float(p.roll_deg), 9), round(float(p.clearance_m), 3)
    (0.0, 0.0, 0.6)
    """
    if not isinstance(terrain, Terrain):
        raise InputError("must be a wits.Terrain", field="terrain")
    if not isinstance(rover, RoverGeometry):
        raise InputError("must be a wits.rovers.RoverGeometry (see wits.rovers.get)", field="rover")
    if mode not in MODES:
        raise InputError(f"must be one of {', '.join(MODES)}, got {mode!r}", field="mode")
    xa, ya = coordinates(x, "x"), coordinates(y, "y")
    ha = finite_array(heading_deg, "heading_deg")
    try:
        np.broadcast_shapes(xa.shape, ya.shape)
    except ValueError:
        raise InputError(f"shape {ya.shape} does not broadcast with x's {xa.shape}", field="y") from None
    try:
        xa, ya, ha = np.broadcast_arrays(xa, ya, ha)
    except ValueError:
        raise InputError(f"shape {ha.shape} does not broadcast with x and y {np.broadcast_shapes(xa.shape, ya.shape)}",
                         field="heading_deg") from None
    shape = xa.shape
    xs, ys = np.ascontiguousarray(xa).ravel(), np.ascontiguousarray(ya).ravel()
    hs = np.radians(np.ascontiguousarray(ha).ravel())
    n = xs.size
    block = np.empty((9, n))
    wheel_z = np.empty((n, 6))
    flags = np.zeros(n, dtype=np.uint8)
    k = pack(rover)
    kernel = solve_small_angle if mode == "small_angle" else solve_exact
    if terrain.in_memory:
        _solve(kernel, terrain, rover, k, xs, ys, hs, block, wheel_z, flags)
    else:
        # A memory-mapped DEM is never read whole: each run of poses works on
        # the crop of terrain around it, with the rover's reach and the
        # clearance/step windows as margin, so results equal the uncropped ones
        # (to rounding: the crop's own origin changes the last bits).
        pad = _reach(rover) + 2 * (belly_spacing(rover) + rover.wheel_radius) + 4 * terrain.cell_size
        for a in range(0, n, CHUNK):
            b = min(a + CHUNK, n)
            view = terrain.crop_around(xs[a:b].min() - pad, ys[a:b].min() - pad,
                                       xs[a:b].max() + pad, ys[a:b].max() + pad)
            part = np.empty((9, b - a))
            _solve(kernel, view, rover, k, xs[a:b], ys[a:b], hs[a:b], part, wheel_z[a:b], flags[a:b])
            block[:, a:b] = part
    o = dict(zip(("z", "pitch", "roll", "tilt", "rocker", "bl", "br", "clear", "step"), block.reshape((9,) + shape)))
    return Poses(
        x=xa.copy(), y=ya.copy(), heading_deg=ha.copy(), z=o["z"], pitch_deg=o["pitch"], roll_deg=o["roll"],
        tilt_deg=o["tilt"], rocker_left_deg=o["rocker"], rocker_right_deg=-o["rocker"],
        bogie_left_deg=o["bl"], bogie_right_deg=o["br"], clearance_m=o["clear"], wheel_step_m=o["step"],
        wheel_z=wheel_z.reshape(shape + (6,)), flags=flags.reshape(shape),
    )


__all__ = ["Poses", "solve_poses", "MODES", "VIOLATIONS"]
