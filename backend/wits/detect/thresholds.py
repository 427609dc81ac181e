"""Detection thresholds and windows, defaulted from the rover's geometry and limits (docs/detection.md)."""
from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict

from ..errors import InputError
from ..validation import positive_float

# The belly margin (nominal clearance less the clearance warning) is compared with
# 3 x the RMS residual of the plane fit: on rough ground the highest point under a
# rover-sized window is about 3 standard deviations above the plane.
ROUGH_EXCURSION = 3.0
ROCK_FRACTION = 0.5   # rocks taller than half a wheel diameter (MER/MSL practice)
MAX_WINDOW_M = 100.0  # far beyond any rover; keeps the halo of a block bounded
MAX_ROCK_FRACTION = 10.0


class Thresholds(BaseModel):
    """What makes a cell a hazard: exceeding any one of these (also the ``thresholds`` a detection answers).

    ``step_m``: height range under a wheel-sized square (``wheel_window_m``);
    ``slope_deg``: slope of the plane fitted over a rover-sized square
    (``window_m``); ``roughness_m``: RMS residual of that fit; a rock is a
    cell more than ``rock_m = rock_fraction * wheel diameter`` above it.

    Examples
    --------
    >>> import wits
    >>> t = Thresholds.for_rover(wits.rovers.get("m2020"))
    >>> t.step_m, t.slope_deg, t.rock_m
    (0.525, 30.0, 0.2625)
    """

    model_config = ConfigDict(frozen=True)

    step_m: float
    slope_deg: float
    roughness_m: float
    rock_fraction: float
    window_m: float
    wheel_window_m: float
    rock_m: float

    @classmethod
    def for_rover(cls, rover, *, step_m=None, slope_deg=None, roughness_m=None, rock_fraction=None,
                  window_m=None) -> "Thresholds":
        """The rover's defaults, each overridden by an argument that is not None.

        Raises :class:`wits.InputError` naming the argument when one is not a
        finite positive number (``slope_deg`` below 90, ``window_m`` at most
        100 m, ``rock_fraction`` at most 10).
        """
        wheel_d = 2.0 * rover.wheel_radius
        limits = rover.limits
        margin = rover.nominal_clearance - limits.min_clearance_m
        if margin <= 0:  # a clearance warning above the nominal clearance: use the clearance itself
            margin = rover.nominal_clearance
        x_min, x_max, y_half = rover.footprint()
        step = limits.max_wheel_step_m if step_m is None else positive_float(step_m, "step_m")
        slope = limits.tilt_deg if slope_deg is None else positive_float(slope_deg, "slope_deg")
        if slope >= 90:
            raise InputError(f"must be below 90°, got {slope:g}", field="slope_deg")
        rough = margin / ROUGH_EXCURSION if roughness_m is None else positive_float(roughness_m, "roughness_m")
        fraction = ROCK_FRACTION if rock_fraction is None else positive_float(rock_fraction, "rock_fraction")
        if fraction > MAX_ROCK_FRACTION:
            raise InputError(f"must be at most {MAX_ROCK_FRACTION:g} wheel diameters, got {fraction:g}",
                             field="rock_fraction")
        window = max(x_max - x_min, 2.0 * y_half) if window_m is None else positive_float(window_m, "window_m")
        if window > MAX_WINDOW_M:
            raise InputError(f"must be at most {MAX_WINDOW_M:g} m, got {window:g}", field="window_m")
        return cls(step_m=float(step), slope_deg=float(slope), roughness_m=float(rough),
                   rock_fraction=float(fraction), window_m=float(window), wheel_window_m=float(wheel_d),
                   rock_m=float(fraction * wheel_d))

    def as_dict(self) -> dict:
        return self.model_dump()

    def __getitem__(self, name: str) -> float:
        """``thresholds["slope_deg"]``: readable by name too, as the dict the client once returned."""
        try:
            return getattr(self, name)
        except AttributeError:
            raise KeyError(name) from None


def window_cells(length_m: float, cell: float) -> int:
    """An odd number of cells, at least 3, spanning about ``length_m`` centre to centre.

    Examples
    --------
    >>> window_cells(0.525, 0.1), window_cells(0.01, 0.1), window_cells(2.8, 0.1)
    (7, 3, 29)
    """
    half = max(int(math.floor(length_m / (2.0 * cell) + 0.5)), 1)
    return 2 * half + 1
