"""A repair's progress: fractions at its steps, and steps within a stretch whose length is unknown.

The repair knows where it stands between its stages (a leg's cost map chunk by chunk, each leg
done), but not how long shortening, tightening or a search's verification will take: those tick
after every batch of poses the :class:`~wits.route.legs.LegChecker` solves, and each tick moves
the fraction part of the way left to the stretch's end, so it keeps moving and never goes back.
Every tick and step calls ``progress``; what it raises (a job's cancel) ends the repair there.
"""
from __future__ import annotations

CREEP_POSES = 1_000_000  # a tick of this many poses would cover half of what is left of a stretch


class Progress:
    """``progress(fraction)`` at :meth:`step` and at every :meth:`tick` within the current :meth:`stretch`.

    Examples
    --------
    >>> seen = []
    >>> p = Progress(seen.append)
    >>> p.step(0.2); p.stretch(0.2, 0.6); p.tick(500_000); p.tick(500_000); p.step(0.6)
    >>> [round(f, 3) for f in seen]
    [0.2, 0.3, 0.375, 0.6]
    """

    def __init__(self, progress=None):
        self.progress = progress if progress is not None else (lambda fraction: None)
        self.at, self.end = 0.0, 0.0

    def step(self, fraction: float) -> None:
        """The work is done up to ``fraction``."""
        self.at = max(self.at, float(fraction))
        self.progress(self.at)

    def stretch(self, start: float, end: float) -> None:
        """Work of unknown length from ``start`` to ``end`` follows; ticks creep toward ``end``."""
        self.at, self.end = max(self.at, float(start)), float(end)

    def tick(self, poses: int) -> None:
        """``poses`` more poses solved within the stretch."""
        if self.end > self.at:
            self.at += (self.end - self.at) * min(0.5, 0.5 * poses / CREEP_POSES)
        self.progress(self.at)
