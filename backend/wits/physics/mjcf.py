"""The MJCF text of a rocker-bogie rover on a height field, generated from its geometry (docs/physics.md).

The body tree follows the linkage of docs/design.md §4: a free chassis whose origin is the
differential axis (§3.5), on it two rockers at ``(0, ±rocker_pivot_y, 0)``, on each rocker its own
wheel and a bogie at ``bogie_pivot``, on each bogie its two wheels. Every rocker and bogie hinge
turns about the body's −y axis, so that a positive joint angle lifts the link's forward end: the
joint values are then the angles of §3.6 as they stand (the right rocker's included). The corner
wheels (front and rear) sit on steering hinges about the link's z axis; every wheel spins about its
y axis, so that a positive rate rolls it forward.
"""
from __future__ import annotations

import math

from ..rover.geometry import RoverGeometry

SIDES = (("left", 1.0), ("right", -1.0))
POSITIONS = ("front", "middle", "rear")
CORNERS = ("front", "rear")  # steered: MSL and M2020 steer their four corner wheels (docs/physics.md)

# Mass fractions of the total (docs/physics.md): wheels with their drive and steering actuators,
# the rocker and bogie tubes; the rest is the chassis (RTG, arm, mast and the warm box).
WHEEL_FRACTION = 0.025      # each of six: 25.6 kg of m2020's 1025 kg
ROCKER_FRACTION = 0.020     # each of two: 20.5 kg
BOGIE_FRACTION = 0.015      # each of two: 15.4 kg
STEER_KG = 0.001            # the steering hinge's own body (MuJoCo wants a mass on each body)

TIMESTEP_S = 0.004
# Reflected inertia of each wheel's drive motor through its gearbox (rotor inertia × ratio²), m2020
# size: an assumption of the order of a small motor behind a ~1000:1 train (docs/physics.md).
ARMATURE_KG_M2 = 10.0


def masses(total_kg: float) -> dict[str, float]:
    """Masses [kg] of the chassis, one wheel, one rocker and one bogie for a rover of ``total_kg``.

    Examples
    --------
    >>> m = masses(1025.0)
    >>> round(m["chassis"] + 6 * m["wheel"] + 2 * m["rocker"] + 2 * m["bogie"] + 4 * STEER_KG, 6)
    1025.0
    >>> round(m["wheel"], 3), round(m["chassis"], 1)
    (25.625, 799.5)
    """
    wheel, rocker, bogie = (f * total_kg for f in (WHEEL_FRACTION, ROCKER_FRACTION, BOGIE_FRACTION))
    chassis = total_kg - 6 * wheel - 2 * rocker - 2 * bogie - 2 * len(CORNERS) * STEER_KG
    return {"chassis": chassis, "wheel": wheel, "rocker": rocker, "bogie": bogie}


def _v(*values: float) -> str:
    return " ".join(f"{v:.9g}" for v in values)


def _box_inertia(mass: float, sx: float, sy: float, sz: float) -> str:
    """``diaginertia`` of a solid box of full sizes sx, sy, sz."""
    k = mass / 12.0
    return _v(k * (sy * sy + sz * sz), k * (sx * sx + sz * sz), k * (sx * sx + sy * sy))


def _link(name: str, a: tuple[float, float, float], b: tuple[float, float, float], mass: float, r: float) -> str:
    """A visual tube from ``a`` to ``b`` and its mass as a thin rod about its midpoint."""
    length = math.dist(a, b)
    mid = tuple((p + q) / 2 for p, q in zip(a, b))
    i = mass * length * length / 12.0 + 1e-3 * mass
    return (f'<inertial pos="{_v(*mid)}" mass="{mass:.9g}" diaginertia="{_v(i, i, i)}"/>'
            f'<geom name="{name}" type="capsule" fromto="{_v(*a, *b)}" size="{r:.9g}" '
            f'contype="0" conaffinity="0" group="1"/>')


def _wheel(rover: RoverGeometry, side: str, pos: str, at: tuple[float, float, float], mass: float) -> str:
    """A wheel (its steering hinge if a corner one) at ``at`` in its parent's frame."""
    r, w = rover.wheel_radius, rover.wheel_width
    name = f"{side}_{pos}"
    armature = ARMATURE_KG_M2 * (r / 0.2625) ** 5  # scales as a wheel's own inertia, m·r²
    spin_ixx = mass * (3 * r * r + w * w) / 12.0
    spin_iyy = mass * r * r / 2.0
    wheel = (f'<body name="wheel_{name}"><joint name="spin_{name}" type="hinge" axis="0 1 0" armature="{armature:.9g}"/>'
             f'<inertial pos="0 0 0" mass="{mass:.9g}" diaginertia="{_v(spin_ixx, spin_iyy, spin_ixx)}"/>'
             f'<geom name="tyre_{name}" class="tyre" type="cylinder" size="{_v(r, w / 2)}" euler="90 0 0"/>'
             '</body>')
    if pos in CORNERS:  # the steering actuator's hinge carries the wheel (one body per joint: no mass)
        return (f'<body name="steer_{name}" pos="{_v(*at)}"><joint name="steer_{name}" type="hinge" axis="0 0 1"/>'
                f'<inertial pos="0 0 0" mass="{STEER_KG}" diaginertia="1e-4 1e-4 1e-4"/>{wheel}</body>')
    return wheel.replace(f'<body name="wheel_{name}">', f'<body name="wheel_{name}" pos="{_v(*at)}">', 1)


def _side(rover: RoverGeometry, side: str, sign: float, m: dict[str, float]) -> str:
    """One rocker with its bogie and three wheels, in the chassis frame."""
    py = sign * rover.rocker_pivot_y
    wheels = {p: getattr(rover.wheels, p) for p in POSITIONS}
    bx, bz = rover.bogie_pivot.x, rover.bogie_pivot.z
    own = "front" if rover.bogie_carries == "middle_rear" else "rear"
    carried = [p for p in POSITIONS if p != own]

    def rel_rocker(a):  # an axle in the rocker's frame (the rocker sits at (0, py, 0))
        return (a.x, sign * a.y - py, a.z)

    def rel_bogie(a):
        return (a.x - bx, sign * a.y - py, a.z - bz)

    tube = 0.03 * rover.wheel_radius / 0.2625 * 2
    own_at = rel_rocker(wheels[own])
    bogie_parts = "".join(_wheel(rover, side, p, rel_bogie(wheels[p]), m["wheel"]) for p in carried)
    bogie_tube = _link(f"bogie_tube_{side}", rel_bogie(wheels[carried[0]]), rel_bogie(wheels[carried[1]]),
                       m["bogie"], tube)
    return (f'<body name="rocker_{side}" pos="{_v(0.0, py, 0.0)}">'
            f'<joint name="rocker_{side}" type="hinge" axis="0 -1 0"/>'
            + _link(f"rocker_tube_{side}", own_at, (bx, 0.0, bz), m["rocker"], tube)
            + _wheel(rover, side, own, own_at, m["wheel"])
            + f'<body name="bogie_{side}" pos="{_v(bx, 0.0, bz)}">'
            f'<joint name="bogie_{side}" type="hinge" axis="0 -1 0"/>'
            + bogie_tube + bogie_parts + '</body></body>')


def rover_xml(rover: RoverGeometry, *, total_mass_kg: float, gravity: float, friction: float,
              hfield: tuple[int, int, float, float, float, float], timestep: float = TIMESTEP_S) -> str:
    """The MJCF document of ``rover`` on a height field.

    ``hfield`` is ``(nrow, ncol, radius_x, radius_y, elevation_z, base_z)`` (MuJoCo's size semantics:
    the field spans ±radius about its geom, which sits at ``(radius_x, radius_y, 0)``: the local frame's
    origin is the field's south-west vertex; its heights are filled in after compiling). The chassis'
    free joint is placed by the caller.

    Examples
    --------
    >>> import mujoco, wits
    >>> xml = rover_xml(wits.rovers.get("m2020"), total_mass_kg=1025.0, gravity=3.721, friction=0.8,
    ...                 hfield=(3, 3, 1.0, 1.0, 1.0, 1.0))
    >>> model = mujoco.MjModel.from_xml_string(xml)
    >>> round(float(model.body_subtreemass[1]), 3), model.neq, model.nu
    (1025.0, 1, 10)
    """
    m = masses(total_mass_kg)
    b = rover.body
    size = (b.x_max - b.x_min, 2 * b.y_half, b.z_top - b.z_bottom)
    centre = ((b.x_max + b.x_min) / 2, 0.0, (b.z_top + b.z_bottom) / 2)
    nrow, ncol, rx, ry, ez, base = hfield
    wheels = [f"{s}_{p}" for s, _ in SIDES for p in POSITIONS]
    corners = [f"{s}_{p}" for s, _ in SIDES for p in CORNERS]
    # Wheel torque limit: three times what holds the whole rover's weight at one wheel's radius, so
    # that no slope a rover drives is torque-limited. The servo's gain gives that weight's torque
    # at a rate error of 0.16 rad/s (m2020's whole drive speed): a stiff servo, stable with the
    # wheels' reflected motor inertia (ARMATURE) under the implicit integrator; stiffer ones chatter.
    weight_torque = total_mass_kg * gravity * rover.wheel_radius
    torque = 3.0 * weight_torque
    spin_kv = weight_torque / 0.16
    steer_kp = 20.0 * weight_torque
    actuators = "".join(f'<velocity name="drive_{w}" joint="spin_{w}" kv="{spin_kv:.9g}" '
                        f'forcerange="{_v(-torque, torque)}" forcelimited="true"/>' for w in wheels)
    actuators += "".join(f'<position name="steer_{w}" joint="steer_{w}" kp="{steer_kp:.9g}" '
                         f'dampratio="1" ctrlrange="-1.75 1.75" ctrllimited="true"/>' for w in corners)
    return f"""<mujoco model="{rover.key}">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="{timestep:.9g}" gravity="0 0 {-gravity:.9g}" integrator="implicitfast" cone="elliptic"
          impratio="10"/>
  <default>
    <default class="tyre"><geom condim="3" friction="{friction:.9g} 0.005 0.0001" contype="1" conaffinity="0"
                                solref="0.02 1" solimp="0.95 0.99 0.002"/></default>
  </default>
  <asset><hfield name="terrain" nrow="{nrow}" ncol="{ncol}" size="{_v(rx, ry, ez, base)}"/></asset>
  <worldbody>
    <geom name="terrain" type="hfield" hfield="terrain" pos="{_v(rx, ry, 0.0)}" contype="0" conaffinity="1"
          friction="{friction:.9g}"/>
    <body name="chassis">
      <freejoint name="chassis"/>
      <inertial pos="{_v(*centre)}" mass="{m['chassis']:.9g}" diaginertia="{_box_inertia(m['chassis'], *size)}"/>
      <geom name="belly" type="box" pos="{_v(*centre)}" size="{_v(*(s / 2 for s in size))}" contype="1"
            conaffinity="0" friction="{friction:.9g}"/>
      {"".join(_side(rover, side, sign, m) for side, sign in SIDES)}
    </body>
  </worldbody>
  <equality><joint name="differential" joint1="rocker_right" joint2="rocker_left" polycoef="0 -1 0 0 0"
                   solref="{2 * timestep:.9g} 1" solimp="0.9999 0.9999 0.001"/></equality>
  <actuator>{actuators}</actuator>
</mujoco>"""
