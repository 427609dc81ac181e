"""The inputs that say how a drive is checked: its waypoints and its settings (step, distances, pose mode).

They sit with the traverse because they are its parameters (:func:`wits.traverse.simulate` takes
exactly these), and below both the stored plans (:mod:`wits.plans`) and the plan files
(:mod:`wits.interchange`), which share them.

Examples
--------
>>> PlanSettings(safe_distance=2.0).collision_distance
0.3
>>> PlanSettings(safe_distance=0.2)
Traceback (most recent call last):
...
pydantic_core._pydantic_core.ValidationError: 1 validation error for PlanSettings
...
"""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, model_validator

from ..errors import InputError
from ..validation import finite_float


def check_distances(safe_distance, collision_distance) -> tuple[float, float]:
    """Both finite and ``safe_distance > collision_distance``: the one place this rule is checked.

    Negative values are allowed: a negative collision distance tolerates the
    footprint overlapping a zone by that much (zones drawn generously).
    Raises :class:`wits.InputError` naming the wrong distance.

    Examples
    --------
    >>> check_distances(1, 0.3)
    (1.0, 0.3)
    >>> check_distances(0.3, 0.3)
    Traceback (most recent call last):
    ...
    wits.errors.InputError: safe_distance: must be greater than collision_distance (0.3), got 0.3
    """
    safe = finite_float(safe_distance, "safe_distance")
    collision = finite_float(collision_distance, "collision_distance")
    if safe <= collision:
        raise InputError(f"must be greater than collision_distance ({collision:g}), got {safe:g}",
                         field="safe_distance")
    return safe, collision


def integral(value):
    """An integral JSON number (``156489.0``) as the integer it is; anything else unchanged, for the
    strict check to refuse (``1.5``, ``"3"``, ``true``). JSON Schema counts ``156489.0`` as an integer,
    and so do JSON encoders that write every number as a double.

    Examples
    --------
    >>> integral(156489.0), integral(1.5), integral("3"), integral(True)
    (156489, 1.5, '3', True)
    """
    if isinstance(value, float) and value.is_integer() and abs(value) <= 2**53:
        return int(value)
    return value


# An integer field of client input: strict, but an integral number written as 3.0 is the integer 3.
JsonInt = Annotated[int, BeforeValidator(integral)]


class StrictIn(BaseModel):
    """A model of client input: unknown fields refused, no NaN or infinity, no coercion."""

    # strict: a JSON value of the documented type only (no false for 0, no "3" for 3).
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, strict=True)


class PlanSettings(StrictIn):
    """How the drive is sampled and classified (docs/design.md §6)."""

    step: float = Field(0.05, gt=0, le=10, description="largest sampling interval along a leg [m]")
    safe_distance: float = Field(1.0, ge=-100, le=1000)
    collision_distance: float = Field(0.3, ge=-100, le=1000)
    mode: Literal["small_angle", "exact"] = Field("exact", description="pose solver: exact (the default), or "
                                                                       "small_angle, the seed's approximation")
    start_heading_deg: float | None = Field(None, ge=0, lt=360, description=(
        "the rover's heading at the first waypoint (compass degrees, clockwise from north): the first "
        "turn in place, to the first leg, is checked from it; absent: the rover faces the first leg"))

    @model_validator(mode="after")
    def _ordered(self):
        check_distances(self.safe_distance, self.collision_distance)  # an InputError is a ValueError: a 422
        return self


class Waypoint(StrictIn):
    """A point the drive passes through, in the terrain's frame [m]."""

    x: float = Field(ge=-1e9, le=1e9)
    y: float = Field(ge=-1e9, le=1e9)
