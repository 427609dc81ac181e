"""What a simulation found: the column arrays, the result, and the WITS classification of margins.

Apart from :mod:`wits.traverse.drive` (:func:`wits.simulate`) so that reading a result (the client, the API's payloads)
never loads the pose solvers.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .hazards import Hazard


CLASSES = np.array(["safe", "risky", "collision"])


class Columns(dict):
    """Column arrays by name, also readable as attributes (``samples.pitch_deg``)."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None

    def __len__(self) -> int:
        return len(self["s"]) if "s" in self else 0


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """What :func:`simulate` found along the drive.

    ``samples`` are column arrays (``s, x, y, z, heading_deg, pitch_deg, ...,
    wheel_z (n×6), margin_m, hazard_class, nearest_hazard, flags``);
    ``segments`` the merged ``(start_s, end_s, class)`` spans; ``hazards`` the given hazards, each with
    its ``z`` filled in (a :class:`~wits.traverse.hazards.FilledHazards`); ``violations``
    the spans of each raised pose flag; ``turns`` the turns in place at the
    waypoints (see :func:`~wits.traverse.turns.check_turns`); ``summary`` the totals.
    """

    samples: Columns
    segments: list[tuple[float, float, str]]
    violations: list[dict]
    summary: dict
    hazards: Sequence[Hazard] = field(default_factory=list)
    turns: list[dict] = field(default_factory=list)


def classify(margin, safe_distance: float, collision_distance: float) -> np.ndarray:
    """Class names per margin: ``safe`` > safe_distance >= ``risky`` > collision_distance >= ``collision``.

    Examples
    --------
    >>> classify(np.array([2.0, 1.0, 0.5, 0.3, -1.0]), 1.0, 0.3).tolist()
    ['safe', 'risky', 'risky', 'collision', 'collision']
    """
    margin = np.asarray(margin)
    code = np.where(margin > safe_distance, 0, np.where(margin > collision_distance, 1, 2))
    return CLASSES[code]
