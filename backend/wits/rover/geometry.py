"""Rover geometry schema (docs/design.md §4) as pydantic models, with physical checks.

All positions are in the body frame (x forward, y left, z up; origin midway
between the rocker pivots) in the nominal pose: on flat ground, all joints at
zero, every axle ``wheel_radius`` above the ground. Only the left side is
given; the right side mirrors y.
"""
from __future__ import annotations

from functools import cached_property
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator
from pydantic_core import PydanticCustomError

from ..errors import GeometryError

WHEEL_NAMES = ("left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear")


class _Model(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class PivotXZ(_Model):
    x: float
    z: float


class Axle(_Model):
    x: float
    y: float = Field(gt=0, description="lateral offset of the wheel plane (left side, > 0)")
    z: float


class Wheels(_Model):
    front: Axle
    middle: Axle
    rear: Axle


class Body(_Model):
    x_min: float
    x_max: float
    y_half: float = Field(gt=0)
    z_bottom: float = Field(description="belly pan plane")
    z_top: float


class Limits(_Model):
    tilt_deg: float = Field(gt=0, lt=90)
    bogie_deg: float = Field(gt=0, lt=90)
    rocker_deg: float = Field(gt=0, lt=90)
    min_clearance_m: float = Field(ge=0)
    max_wheel_step_m: float = Field(gt=0)


class RoverGeometry(_Model):
    """A rocker-bogie rover, as served by ``GET /api/rovers/{key}``.

    Examples
    --------
    >>> import wits
    >>> g = wits.rovers.get("m2020")
    >>> g.wheel_positions().shape
    (6, 3)
    """

    key: str = Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_.-]+$")
    name: str = Field(min_length=1, max_length=200)
    wheel_radius: float = Field(gt=0)
    wheel_width: float = Field(gt=0)
    bogie_carries: Literal["middle_rear", "front_middle"]
    rocker_pivot_y: float = Field(gt=0)
    bogie_pivot: PivotXZ
    wheels: Wheels
    body: Body
    limits: Limits
    source: str = Field(default="", description="where the numbers come from")
    # Nominal mobility (docs/commands.md): what a command sequence's durations are computed from. Optional,
    # so a custom geometry written before them still loads; the presets carry sourced values.
    drive_speed_mps: float | None = Field(default=None, gt=0, le=100, description=(
        "nominal straight-drive speed on flat hard ground [m/s]"))
    turn_rate_deg_s: float | None = Field(default=None, gt=0, le=3600, description=(
        "nominal turn-in-place rate about the body origin [deg/s]; absent: derived from drive_speed_mps "
        "(the farthest wheel at that speed, wits.rover.geometry.pivot_rate_deg_s)"))

    @model_validator(mode="after")
    def _physically_possible(self):
        try:
            check_geometry(self)
        except GeometryError as exc:
            raise PydanticCustomError(
                "invalid_geometry", "{message}", {"message": exc.message, "field": exc.field}
            ) from None
        return self

    # -- derived quantities (cached: the model is frozen) -------------------
    @cached_property
    def _left(self) -> np.ndarray:
        w = self.wheels
        return np.array([[a.x, a.y, a.z] for a in (w.front, w.middle, w.rear)])

    def wheel_positions(self) -> np.ndarray:
        """Axle centres of the six wheels in the body frame, shape (6, 3)."""
        right = self._left * np.array([1.0, -1.0, 1.0])
        return np.vstack([self._left, right])

    @property
    def axle_z(self) -> float:
        """Body-frame height of every axle in the nominal pose."""
        return float(self.wheels.middle.z)

    @property
    def ground_z(self) -> float:
        """Body-frame height of the flat ground in the nominal pose."""
        return self.axle_z - self.wheel_radius

    @property
    def nominal_clearance(self) -> float:
        return self.body.z_bottom - self.ground_z

    def footprint(self) -> tuple[float, float, float]:
        """``(x_min, x_max, y_half)`` of the contact-patch rectangle (docs/design.md §6)."""
        xs = self._left[:, 0]
        y_half = float(self._left[:, 1].max() + self.wheel_width / 2)
        return float(xs.min() - self.wheel_radius), float(xs.max() + self.wheel_radius), y_half


def pivot_rate_deg_s(speed_mps, wheel_xy) -> float:
    """The turn-in-place rate about the body origin at which the farthest wheel rolls at ``speed_mps``.

    In a pivot turn each wheel centre moves on a circle about the body origin (docs/design.md §6.8);
    the farthest one (a corner wheel) travels fastest, so its wheel speed limits the rate:
    ``rate = speed / max(hypot(x, y))``.

    Examples
    --------
    >>> round(pivot_rate_deg_s(0.042, [(0.881, 1.0625), (-0.304, 1.1845), (-1.379, 1.0625)]), 3)
    1.382
    """
    xy = np.asarray(wheel_xy, dtype=float).reshape(-1, 2)
    return float(np.degrees(speed_mps / np.hypot(xy[:, 0], xy[:, 1]).max()))


def check_geometry(g: RoverGeometry) -> None:
    """Raise :class:`GeometryError` naming the field if ``g`` cannot exist."""
    w, b, p = g.wheels, g.body, g.bogie_pivot
    if not (w.front.x > w.middle.x > w.rear.x):
        raise GeometryError("wheels must be ordered front.x > middle.x > rear.x", field="wheels.middle.x")
    for name in ("front", "middle", "rear"):
        axle = getattr(w, name)
        if axle.z >= 0:
            raise GeometryError(
                f"the {name} wheel axle (z={axle.z:g}) must be below the rocker pivot (z=0)",
                field=f"wheels.{name}.z",
            )
        if abs(axle.z - w.middle.z) > 1e-3:
            raise GeometryError(
                f"every axle must be wheel_radius above flat ground in the nominal pose; "
                f"{name}.z={axle.z:g} differs from middle.z={w.middle.z:g}",
                field=f"wheels.{name}.z",
            )
    if g.bogie_carries == "middle_rear":
        fore, aft, rocker_wheel = w.middle, w.rear, "front"
        if not (p.x < 0 < w.front.x):
            raise GeometryError("the rocker pivot (x=0) must lie between the bogie pivot and the front wheel",
                                field="bogie_pivot.x")
    else:
        fore, aft, rocker_wheel = w.front, w.middle, "rear"
        if not (w.rear.x < 0 < p.x):
            raise GeometryError("the rocker pivot (x=0) must lie between the rear wheel and the bogie pivot",
                                field="bogie_pivot.x")
    if not (aft.x < p.x < fore.x):
        raise GeometryError(f"the bogie pivot x={p.x:g} must lie between its wheels ({aft.x:g}..{fore.x:g})",
                            field="bogie_pivot.x")
    if p.z <= w.middle.z:
        raise GeometryError(f"the bogie pivot (z={p.z:g}) must be above its wheel axles (z={w.middle.z:g})",
                            field="bogie_pivot.z")
    if b.x_min >= b.x_max:
        raise GeometryError("body.x_min must be < body.x_max", field="body.x_min")
    if b.z_bottom >= b.z_top:
        raise GeometryError("body.z_bottom must be < body.z_top", field="body.z_bottom")
    ground = w.middle.z - g.wheel_radius
    if b.z_bottom <= ground:
        raise GeometryError(f"the belly (z={b.z_bottom:g}) must be above the ground (z={ground:g})",
                            field="body.z_bottom")
    if g.wheel_radius >= -w.middle.z + 10:  # absurd scale guard keeps solver numbers sane
        raise GeometryError("wheel_radius is implausibly large for this linkage", field="wheel_radius")
    _ = rocker_wheel
