"""Words for where and why a route is blocked: a hazard by its comment and place, or the ground."""
from __future__ import annotations

import numpy as np

from ..rover.flags import PoseFlag
from ..rover.poses import solve_poses

PROBE_HEADINGS_DEG = np.arange(0.0, 360.0, 5.0)


def _hazard_words(hazard, k: int) -> str:
    name = f"'{hazard.comment}'" if hazard.comment else f"#{k + 1}"
    return f"hazard {name} at ({hazard.x:.1f}, {hazard.y:.1f})"


def unsafe_everywhere(checker, point) -> str | None:
    """Why the rover cannot stand at ``point`` at any heading, or None if it can at some.

    Examples
    --------
    >>> import numpy as np, wits
    >>> from wits.route.legs import LegChecker
    >>> flat = wits.Terrain.from_array(np.zeros((200, 200)), cell_size=0.1)
    >>> check = LegChecker(flat, wits.rovers.get("m2020"), [wits.Hazard(x=10, y=10, radius=1, comment="rock")],
    ...                    0.1, 1.0, "small_angle")
    >>> unsafe_everywhere(check, (10.0, 11.5))
    "within 1.00 m (the safe distance) of hazard 'rock' at (10.0, 10.0) at every heading"
    >>> unsafe_everywhere(check, (4.0, 4.0)) is None
    True
    """
    x = np.full(PROBE_HEADINGS_DEG.size, float(point[0]))
    y = np.full(PROBE_HEADINGS_DEG.size, float(point[1]))
    margin, nearest = checker.index.margins(x, y, PROBE_HEADINGS_DEG, checker.footprint)
    poses = solve_poses(checker.terrain, checker.geometry, x, y, PROBE_HEADINGS_DEG, mode=checker.mode)
    clear = margin > checker.safe
    if (clear & (poses.flags == 0)).any():
        return None
    if not clear.any():
        k = int(nearest[int(np.argmax(margin))])
        return f"within {checker.safe:.2f} m (the safe distance) of {_hazard_words(checker.hazards[k], k)} " \
               "at every heading"
    flags = PoseFlag(int(np.bitwise_or.reduce(poses.flags[clear])))
    return f"off the terrain or past the rover's limits at every heading ({', '.join(flags.names())})"


def what_blocks(checker, place, toward) -> str:
    """The hazard hemming the rover in at ``place`` (facing ``toward``), or the ground if none is near."""
    dx, dy = float(toward[0] - place[0]), float(toward[1] - place[1])
    heading = np.degrees(np.arctan2(dx, dy)) % 360.0
    reach = np.hypot(max(abs(checker.footprint[0]), abs(checker.footprint[1])), checker.footprint[2])
    ahead = np.array([place[0] + dx / max(np.hypot(dx, dy), 1e-9) * reach,
                      place[1] + dy / max(np.hypot(dx, dy), 1e-9) * reach])
    margin, nearest = checker.index.margins(np.array([place[0], ahead[0]]), np.array([place[1], ahead[1]]),
                                            np.array([heading, heading]), checker.footprint)
    k = int(np.argmin(margin))
    if np.isfinite(margin[k]) and margin[k] <= checker.safe + reach:
        j = int(nearest[k])
        return f"blocked by {_hazard_words(checker.hazards[j], j)}"
    return "blocked by ground beyond the rover's limits (slope, rocks or steps)"
