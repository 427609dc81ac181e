"""``RoverModel``: a rover's MuJoCo model on the terrain around a route (docs/physics.md).

The terrain becomes a MuJoCo height field of the DEM's own cells, cropped, never decimated: one
vertex per cell centre (design.md §3.3), so the vertex spacing is the cell size. MuJoCo spans a
field of ``ncol`` vertices over ``2·radius_x``, so ``radius_x = (ncol − 1)·dx / 2``, and its first
data row is the southern one (the DEM's last). The model works in a local frame whose origin is the
crop's south-west cell centre at the crop's lowest height, so that MuJoCo's numbers stay small on a
DEM in a planetary CRS; ``to_local``/``to_world`` convert.
"""
from __future__ import annotations

import logging
import math

import mujoco
import numpy as np

from ..errors import InputError, TerrainError
from ..rover.geometry import WHEEL_NAMES, RoverGeometry
from . import mjcf

log = logging.getLogger("wits.physics")
# MuJoCo's own warning handler appends to MUJOCO_LOG.TXT in the working directory: a server writes
# no stray files (docs/security.md), so its warnings go to the log instead.
mujoco.set_mju_user_warning(lambda message: log.warning("MuJoCo: %s", message.strip()))

# Total masses [kg] (docs/physics.md has the sources); another rover scales m2020's with its wheel's cube.
TOTAL_MASS_KG = {"m2020": 1025.0, "msl": 899.0, "mer": 174.0, "sojourner": 11.5, "osr": 13.0}
MARS_GRAVITY = 3.721          # m/s², NASA Mars fact sheet
SOIL_FRICTION = 0.8           # Coulomb coefficient, default (docs/physics.md)
MARGIN_M = 3.0                # terrain kept around the box beyond the rover's own reach
BASE_M = 1.0                  # depth of the field's base box under its lowest point


def total_mass(rover: RoverGeometry) -> float:
    """The rover's mass [kg]: a preset's published figure, else m2020's scaled with the wheel's cube."""
    if rover.key in TOTAL_MASS_KG:
        return TOTAL_MASS_KG[rover.key]
    return TOTAL_MASS_KG["m2020"] * (rover.wheel_radius / 0.2625) ** 3


class RoverModel:
    """A compiled MuJoCo model of ``rover`` on ``terrain`` around a box.

    Parameters
    ----------
    terrain : wits.Terrain
        The DEM; the field is its cells around ``around`` (plus the rover's reach), at its own cell size.
    rover : wits.rovers.RoverGeometry
        The geometry the pose solvers read (design.md §4).
    around : (x_min, y_min, x_max, y_max), optional
        World box the rover will stay in (a route's bounds). Default: the whole terrain.
    soil_friction : float
        Wheel–soil Coulomb friction coefficient (default 0.8, docs/physics.md).
    gravity : float
        m/s² (default Mars, 3.721).

    Examples
    --------
    >>> import numpy as np, wits
    >>> t = wits.Terrain.from_array(np.zeros((20, 30)), cell_size=0.5)
    >>> m = RoverModel(t, wits.rovers.get("m2020"), around=(5, 3, 10, 7))
    >>> size = m.model.hfield_size[0]  # radius_x, radius_y: (n − 1) vertex spacings of one cell
    >>> float(2 * size[0] / (m.model.hfield_ncol[0] - 1)), float(2 * size[1] / (m.model.hfield_nrow[0] - 1))
    (0.5, 0.5)
    """

    def __init__(self, terrain, rover: RoverGeometry, around=None, soil_friction: float = SOIL_FRICTION,
                 gravity: float = MARS_GRAVITY):
        if not (isinstance(soil_friction, (int, float)) and math.isfinite(soil_friction) and soil_friction > 0):
            raise InputError(f"soil_friction must be a positive number, got {soil_friction!r}", field="soil_friction")
        if not (isinstance(gravity, (int, float)) and math.isfinite(gravity) and gravity > 0):
            raise InputError(f"gravity must be a positive number, got {gravity!r}", field="gravity")
        self.terrain, self.rover = terrain, rover
        self.soil_friction, self.gravity = float(soil_friction), float(gravity)
        self.mass_kg = total_mass(rover)
        z, (x0, y0) = self._crop(terrain, around, rover)
        self.heights = z                                  # (rows, cols), row 0 south, at cell centres
        self.origin = (x0, y0, float(z.min()))            # world position of the local frame's origin
        self.cell_size = tuple(float(v) for v in terrain.resolution)
        dx, dy = self.cell_size
        rows, cols = z.shape
        self.shape = (rows, cols)
        rx, ry = (cols - 1) * dx / 2, (rows - 1) * dy / 2
        relief = max(float(z.max() - z.min()), 1e-6)
        xml = mjcf.rover_xml(rover, total_mass_kg=self.mass_kg, gravity=self.gravity, friction=self.soil_friction,
                             hfield=(rows, cols, rx, ry, relief, BASE_M))
        self.xml = xml
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.model.hfield_data[:] = ((z - z.min()) / relief).astype(np.float32).ravel()
        self.data = mujoco.MjData(self.model)
        self.ids = _ids(self.model)

    @staticmethod
    def _crop(terrain, around, rover):
        (ox, oy), (dx, dy), (rows, cols) = terrain.origin, terrain.resolution, terrain.shape
        reach = float(np.abs(rover.wheel_positions()[:, :2]).max()) * math.sqrt(2) + rover.wheel_radius + MARGIN_M
        x_min, y_min, x_max, y_max = terrain.bounds if around is None else around
        if not all(math.isfinite(float(v)) for v in (x_min, y_min, x_max, y_max)) or x_min > x_max or y_min > y_max:
            raise InputError(f"around must be (x_min, y_min, x_max, y_max), got {around!r}", field="around")
        # Cell-centre indices inside the box grown by the reach; the centre of column c is ox + (c + ½)·dx.
        c0 = max(int(math.floor((x_min - reach - ox) / dx - 0.5)), 0)
        c1 = min(int(math.ceil((x_max + reach - ox) / dx - 0.5)), cols - 1)
        r0 = max(int(math.floor((oy - y_max - reach) / dy - 0.5)), 0)
        r1 = min(int(math.ceil((oy - y_min + reach) / dy - 0.5)), rows - 1)
        if c1 - c0 < 1 or r1 - r0 < 1:
            raise InputError("the box around the route is not on the terrain", field="around")
        z = np.asarray(terrain.z[r0:r1 + 1, c0:c1 + 1], dtype=np.float64)
        bad = ~np.isfinite(z)
        if bad.any():
            r, c = np.argwhere(bad)[0]
            raise TerrainError(
                f"the terrain has {int(bad.sum())} nodata cell(s) around the route (the first at x={ox + (c0 + c + 0.5) * dx:.2f}, "
                f"y={oy - (r0 + r + 0.5) * dy:.2f}); MuJoCo's height field cannot hold a hole", field="around")
        # South-west vertex: the last row's first centre.
        return z[::-1].copy(), (ox + (c0 + 0.5) * dx, oy - (r1 + 0.5) * dy)

    def to_local(self, x, y, z=None):
        """World to model coordinates (numpy arrays broadcast)."""
        lx, ly = np.asarray(x, float) - self.origin[0], np.asarray(y, float) - self.origin[1]
        return (lx, ly) if z is None else (lx, ly, np.asarray(z, float) - self.origin[2])

    def to_world(self, lx, ly, lz=None):
        """Model to world coordinates."""
        x, y = np.asarray(lx, float) + self.origin[0], np.asarray(ly, float) + self.origin[1]
        return (x, y) if lz is None else (x, y, np.asarray(lz, float) + self.origin[2])

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """World box of the field's vertices (cell centres)."""
        dx, dy = self.cell_size
        rows, cols = self.shape
        return (self.origin[0], self.origin[1], self.origin[0] + (cols - 1) * dx, self.origin[1] + (rows - 1) * dy)

    def field_height(self, x, y):
        """The height of MuJoCo's triangulated field at world points (its two triangles per cell).

        MuJoCo splits each cell along the diagonal from its south-west to its north-east vertex
        (``engine_collision_convex.c``: prisms built from rows r and r + 1); wits interpolates
        bilinearly (design.md §3.3). NaN outside the field.
        """
        dx, dy = self.cell_size
        lx, ly = self.to_local(x, y)
        u, v = lx / dx, ly / dy
        rows, cols = self.shape
        inside = (u >= 0) & (u <= cols - 1) & (v >= 0) & (v <= rows - 1)
        c = np.clip(np.floor(u).astype(int), 0, cols - 2)
        r = np.clip(np.floor(v).astype(int), 0, rows - 2)
        fu, fv = u - c, v - r
        z = self.heights
        h00, h01, h10, h11 = z[r, c], z[r, c + 1], z[r + 1, c], z[r + 1, c + 1]
        lower = fu >= fv  # below the diagonal: the triangle (r, c), (r, c+1), (r+1, c+1)
        h = np.where(lower, h00 + fu * (h01 - h00) + fv * (h11 - h01), h00 + fv * (h10 - h00) + fu * (h11 - h10))
        return np.where(inside, h, np.nan)


def _ids(model) -> dict:
    """Addresses of the joints and actuators the settle and the drive read and write."""
    def jnt(name):
        j = model.joint(name)
        return int(j.qposadr[0]), int(j.dofadr[0])

    wheels = list(WHEEL_NAMES)
    return {
        "free": jnt("chassis"),
        "rocker": [jnt("rocker_left"), jnt("rocker_right")],
        "bogie": [jnt("bogie_left"), jnt("bogie_right")],
        "spin": [jnt(f"spin_{w}") for w in wheels],
        "steer": {w: jnt(f"steer_{w}") for w in wheels if w.split("_")[1] in mjcf.CORNERS},
        "drive_act": [model.actuator(f"drive_{w}").id for w in wheels],
        "steer_act": {w: model.actuator(f"steer_{w}").id for w in wheels if w.split("_")[1] in mjcf.CORNERS},
        "wheel_body": [model.body(f"wheel_{w}").id for w in wheels],
        "chassis": model.body("chassis").id,
    }
