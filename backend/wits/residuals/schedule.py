"""The predicted progress of a drive in time: how far along the plan, facing which way, at each second."""
from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class Schedule:
    """Breakpoints of the predicted progress: at ``t_s[i]`` the rover is ``s[i]`` along the plan facing
    ``heading_deg[i]``; linear in between (a drive at constant speed, a turn at a constant rate).

    Headings are unwrapped as given: a turn from 350° to 10° is written 350 → 370, so that it is
    interpolated through north the way the rover turns.
    """

    t_s: np.ndarray
    s: np.ndarray
    heading_deg: np.ndarray

    def __post_init__(self):
        t, s, h = (np.asarray(v, dtype=float).ravel() for v in (self.t_s, self.s, self.heading_deg))
        if not (len(t) == len(s) == len(h) >= 1) or not all(np.isfinite(v).all() for v in (t, s, h)):
            raise InputError("a schedule needs finite t_s, s and heading_deg of one length", field="schedule")
        if np.any(np.diff(t) < 0):
            raise InputError("a schedule's times must not decrease", field="schedule.t_s")
        object.__setattr__(self, "t_s", t)
        object.__setattr__(self, "s", s)
        object.__setattr__(self, "heading_deg", h)

    def at(self, t):
        """The predicted ``(s, heading_deg)`` at times ``t`` (held before the start and after the end).

        Examples
        --------
        >>> sched = Schedule(t_s=[0, 9, 19], s=[0, 0, 0.42], heading_deg=[350, 380, 380])
        >>> s, h = sched.at(np.array([4.5, 14.0]))
        >>> s.round(3).tolist(), h.round(3).tolist()
        ([0.0, 0.21], [5.0, 20.0])
        """
        t = np.asarray(t, dtype=float)
        return np.interp(t, self.t_s, self.s), np.interp(t, self.t_s, self.heading_deg) % 360.0

    @classmethod
    def from_commands(cls, commands: Iterable[Mapping], start_heading_deg: float | None = None) -> "Schedule":
        """The schedule of a command sequence (docs/commands.md): each command's ``start`` and ``end``
        ``{t_s, heading_deg}``; a drive's ``distance_m`` advances ``s``, a turn's ``angle_deg`` turns.

        Examples
        --------
        >>> cmds = [{"kind": "turn", "angle_deg": 20.0, "start": {"t_s": 0.0, "heading_deg": 350.0},
        ...          "end": {"t_s": 2.0, "heading_deg": 10.0}},
        ...         {"kind": "drive", "distance_m": 4.2, "start": {"t_s": 2.0, "heading_deg": 10.0},
        ...          "end": {"t_s": 102.0, "heading_deg": 10.0}}]
        >>> Schedule.from_commands(cmds).heading_deg.tolist()
        [350.0, 370.0, 370.0]
        """
        t, s, h = [], [], []
        for i, c in enumerate(commands):
            try:
                t0, t1 = float(c["start"]["t_s"]), float(c["end"]["t_s"])
                h0 = float(c["start"]["heading_deg"])
                if not t:
                    t, s, h = [t0], [0.0], [h0 if start_heading_deg is None else float(start_heading_deg)]
                kind = c["kind"]
                if kind == "turn":
                    step_s, step_h = 0.0, float(c["angle_deg"])
                elif kind == "drive":
                    step_s, step_h = float(c["distance_m"]), 0.0
            except (KeyError, TypeError, ValueError) as e:
                raise InputError(f"command {i} is not a command of a sequence ({e})", field=f"commands[{i}]") from None
            if kind not in ("turn", "drive"):
                raise InputError(f"command {i}: unknown kind {kind!r}", field=f"commands[{i}].kind")
            t.append(t1), s.append(s[-1] + step_s), h.append(h[-1] + step_h)
        if not t:
            raise InputError("a sequence without commands has no schedule", field="commands")
        return cls(np.array(t), np.array(s), np.array(h))
