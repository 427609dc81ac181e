"""Rover presets with the source or derivation of every number.

Frames: public models measure from the ground under the middle axle; the
schema's body frame has its origin at the rocker pivot. So every preset is
written in the public numbers (``_from_ground``) and converted once: body
x = x - pivot_x, body z = h - pivot_h. Axles sit exactly ``wheel_radius``
above the ground (the schema's nominal pose).
"""
from __future__ import annotations

import math

from .geometry import RoverGeometry, pivot_rate_deg_s


def _from_ground(*, key, name, source, wheel_d, wheel_width, bogie_carries, pivot_x, pivot_h, pivot_y,
                 bogie_x, bogie_h, front, middle, rear, body, limits, drive_speed) -> RoverGeometry:
    """Build a geometry from numbers measured from the ground under the middle axle.

    ``front``/``middle``/``rear`` are ``(x, track)`` of each axle; ``body`` is
    ``(x_min, x_max, y_half, h_bottom, h_top)`` in the same ground frame. ``drive_speed`` is the
    nominal speed [m/s]; the turn-in-place rate is derived from it and the wheel positions
    (:func:`~wits.rover.geometry.pivot_rate_deg_s`: the farthest wheel, a corner one, at that speed),
    since no mission publishes its pivot rate.
    """
    r = wheel_d / 2

    def axle(x, track):
        return {"x": x - pivot_x, "y": track / 2, "z": r - pivot_h}

    x_min, x_max, y_half, h_bottom, h_top = body
    wheels = {"front": axle(*front), "middle": axle(*middle), "rear": axle(*rear)}
    rate = pivot_rate_deg_s(drive_speed, [(a["x"], a["y"]) for a in wheels.values()])
    return RoverGeometry.model_validate({
        "key": key, "name": name, "source": source,
        "drive_speed_mps": drive_speed, "turn_rate_deg_s": round(rate, 3),
        "wheel_radius": r, "wheel_width": wheel_width, "bogie_carries": bogie_carries,
        "rocker_pivot_y": pivot_y,
        "bogie_pivot": {"x": bogie_x - pivot_x, "z": bogie_h - pivot_h},
        "wheels": wheels,
        "body": {"x_min": x_min - pivot_x, "x_max": x_max - pivot_x, "y_half": y_half,
                 "z_bottom": h_bottom - pivot_h, "z_top": h_top - pivot_h},
        "limits": limits,
    })


# MSL operations practice (docs/design.md §4): tilt 30° hard, bogie 17°, differential 7°
# nominal, belly clearance warning below 0.15 m, a wheel step up to one diameter.
def _msl_limits(wheel_d):
    return {"tilt_deg": 30.0, "bogie_deg": 17.0, "rocker_deg": 7.0,
            "min_clearance_m": 0.15, "max_wheel_step_m": wheel_d}


# Perseverance. Linkage: JPL's m2020 URDF (nasa-jpl/m2020-urdf-models, rover/m2020.urdf,
# chassis frame on the ground under the middle axle): differential pivots (0.30402,
# ±0.79959, 0.89288), bogie pivots (-0.44998, 0.66288), axles front 1.18502 / rear
# -1.07498, tracks 2.125 / 2.369. Wheel Ø 52.5 cm (NASA rover/wheels page); width
# 0.40 m (the URDF wheel inertia is that of a 0.525 x 0.40 x 0.525 box). Body: the
# URDF chassis inertia is a 2.0 x 1.4 x 1.0 m box centred 0.090 m ahead of the middle
# axle; its bottom is put at NASA's quoted ~0.60 m ground clearance.
M2020 = _from_ground(
    key="m2020", name="Mars 2020 Perseverance",
    source="nasa-jpl/m2020-urdf-models rover/m2020.urdf; NASA mars2020 rover pages (wheel Ø, clearance)",
    wheel_d=0.525, wheel_width=0.40, bogie_carries="middle_rear",
    pivot_x=0.30402, pivot_h=0.89288, pivot_y=0.79959, bogie_x=-0.44998, bogie_h=0.66288,
    front=(1.18502, 2.125), middle=(0.0, 2.369), rear=(-1.07498, 2.125),
    body=(0.090 - 1.0, 0.090 + 1.0, 0.70, 0.60, 1.60), limits=_msl_limits(0.525),
    # NASA Mars 2020 rover page: top speed on flat hard ground 0.042 m/s (152 m/h). Pivot rate
    # derived: the rear corner wheel, 1.741 m from the body origin, at that speed: 1.382 deg/s.
    drive_speed=0.042,
)

# Curiosity. Linkage: Project Chrono src/chrono_models/robot/curiosity/Curiosity.cpp
# (z up from the ground): wheels front (1.095, ±1.063), middle (-0.089, ±1.194), rear
# (-1.163, ±1.063), radius 0.25, width 0.40; rocker pivot (0.214, ±0.604, 0.8754);
# bogie pivot (-0.54, 0.6433). Shifted here so x is measured from the middle axle.
# Body: Chrono gives only a mesh; MSL and M2020 share the chassis design, so the M2020
# box is reused, bottom at NASA's ~0.60 m ground clearance (mars.nasa.gov/resources/74).
MSL = _from_ground(
    key="msl", name="Mars Science Laboratory Curiosity",
    source="projectchrono/chrono Curiosity.cpp; NASA MSL fact sheet (clearance); body box from m2020",
    wheel_d=0.50, wheel_width=0.40, bogie_carries="middle_rear",
    pivot_x=0.214 + 0.089, pivot_h=0.8754, pivot_y=0.604, bogie_x=-0.54 + 0.089, bogie_h=0.6433,
    front=(1.095 + 0.089, 2.126), middle=(0.0, 2.388), rear=(-1.163 + 0.089, 2.126),
    body=(0.090 - 1.0, 0.090 + 1.0, 0.70, 0.60, 1.60), limits=_msl_limits(0.50),
    # NASA MSL rover page: top speed on flat hard ground 0.04 m/s (4 cm/s). Pivot rate derived: the
    # rear corner wheel, 1.740 m from the body origin, at that speed: 1.317 deg/s.
    drive_speed=0.04,
)

# Spirit / Opportunity. No public linkage model exists, so MSL's linkage is scaled by
# the wheel-diameter ratio 0.26 / 0.50 = 0.52 (MER's rocker-bogie is the same design
# family). Checks against public MER figures: wheelbase 1.17 m + one wheel = 1.43 m
# within the 1.6 m overall length; ground clearance 0.31 m; corner track 1.11 m vs.
# "about 1 m between wheel tracks" in NASA captions; 20 cm obstacles < 1 wheel Ø.
_K = 0.26 / 0.50
MER = _from_ground(
    key="mer", name="Mars Exploration Rover (Spirit, Opportunity)",
    source="derived: MSL linkage scaled by wheel Ø ratio 0.52; NASA MER fact sheet (0.26 m wheels, 1.6 m long)",
    wheel_d=0.26, wheel_width=0.40 * _K, bogie_carries="middle_rear",
    pivot_x=0.303 * _K, pivot_h=0.8754 * _K, pivot_y=0.604 * _K, bogie_x=-0.451 * _K, bogie_h=0.6433 * _K,
    front=(1.184 * _K, 2.126 * _K), middle=(0.0, 2.388 * _K), rear=(-1.074 * _K, 2.126 * _K),
    body=(-0.91 * _K, 1.09 * _K, 0.70 * _K, 0.60 * _K, 1.60 * _K), limits=_msl_limits(0.26),
    # NASA MER rover page: top speed on flat hard ground 0.05 m/s (5 cm/s). Pivot rate derived: the
    # rear corner wheel, 0.905 m from the body origin, at that speed: 3.167 deg/s.
    drive_speed=0.05,
)

# Open Source Rover. nasa-jpl/osr-rover-code physical_properties.yaml: wheel radius
# 0.075, d2 = d3 = 0.267 (middle to front / rear axle), d1 = 0.184 (corner half-track),
# d4 = 0.2556 (middle half-track); osr.urdf.xacro: rocker pivot x +0.0163, y ±0.1811,
# h 0.270, bogie travel ±0.5 rad; bogie pivot x +0.116, h 0.18 (docs/design.md §4). Body: the
# 328 x 232 x 96 mm beam frame (open-source-rover mechanical/body), hung with its top at
# the pivot height. Wheel width 0.06 m is an estimate (not published).
OSR = _from_ground(
    key="osr", name="JPL Open Source Rover",
    source="nasa-jpl/osr-rover-code physical_properties.yaml and osr.urdf.xacro; open-source-rover body README",
    wheel_d=0.15, wheel_width=0.06, bogie_carries="front_middle",
    pivot_x=0.0163, pivot_h=0.270, pivot_y=0.1811, bogie_x=0.116, bogie_h=0.18,
    front=(0.267, 2 * 0.184), middle=(0.0, 2 * 0.2556), rear=(-0.267, 2 * 0.184),
    body=(0.0163 - 0.164, 0.0163 + 0.164, 0.116, 0.270 - 0.096, 0.270),
    limits={"tilt_deg": 30.0, "bogie_deg": 28.0, "rocker_deg": 15.0,
            "min_clearance_m": 0.05, "max_wheel_step_m": 0.15},
    # osr-rover-code osr_params.yaml drive_no_load_rpm 31 and rover.py's max_vel = wheel_radius *
    # rpm / 60 * 2 pi: 0.2435 m/s (no load). Pivot rate derived: the rear corner wheel, 0.338 m from
    # the body origin, at that speed: 41.3 deg/s (rover.py pivots about the middle axle instead, its
    # corner wheels at hypot(d1, d3) = 0.324 m: 43.0 deg/s).
    drive_speed=round(0.075 * 31 / 60 * 2 * math.pi, 4),
)

# Sojourner. NASA MPF rover page: 630 x 480 mm, 280 mm tall, 130 mm ground clearance;
# wheels 13 cm. Its rocker carries the rear wheel and the bogie the front pair, like
# OSR, whose x proportions are scaled to Sojourner's wheelbase (0.63 - 0.13 = 0.50 m,
# factor 0.936). Pivot heights 0.20 / 0.135 m put the rocker mid-body between the
# 0.13 m belly and 0.28 m top. All wheels on one 0.415 m track (0.48 m overall width
# less one 0.065 m wheel width, itself an estimate).
_S = 0.50 / 0.534
SOJOURNER = _from_ground(
    key="sojourner", name="Mars Pathfinder Sojourner",
    source="derived: NASA MPF rover page (size, clearance, wheel Ø); OSR linkage proportions",
    wheel_d=0.13, wheel_width=0.065, bogie_carries="front_middle",
    pivot_x=0.0163 * _S, pivot_h=0.20, pivot_y=0.15, bogie_x=0.116 * _S, bogie_h=0.135,
    front=(0.267 * _S, 0.415), middle=(0.0, 0.415), rear=(-0.267 * _S, 0.415),
    body=(-0.24, 0.21, 0.15, 0.13, 0.28),
    limits={"tilt_deg": 30.0, "bogie_deg": 28.0, "rocker_deg": 15.0,
            "min_clearance_m": 0.05, "max_wheel_step_m": 0.13},
    # NASA MPF rover page: a speed of about 0.01 m/s (0.4 in/s). Pivot rate derived: the rear
    # wheel, 0.337 m from the body origin, at that speed: 1.701 deg/s.
    drive_speed=0.01,
)

PRESETS: dict[str, RoverGeometry] = {g.key: g for g in (M2020, MSL, MER, OSR, SOJOURNER)}
