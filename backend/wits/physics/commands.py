"""The primitive commands a simulated drive takes (loop.md B), checked, with their nominal durations.

The physics never imports the command sequence (``wits.commands``): a sequence's commands are passed
as these plain dicts. A turn's missing ``rate_deg_s`` and a drive's missing ``speed_mps`` are the
rover's ``turn_rate_deg_s`` and ``drive_speed_mps`` where its schema has them.
"""
from __future__ import annotations

import math

from ..errors import InputError

KINDS = {"turn": ("angle_deg", "rate_deg_s"), "drive": ("distance_m", "speed_mps")}
ROVER_DEFAULTS = {"rate_deg_s": "turn_rate_deg_s", "speed_mps": "drive_speed_mps"}


def _number(value, field: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"must be a finite number, got {value!r}", field=field)
    if positive and value <= 0:
        raise InputError(f"must be > 0, got {value!r}", field=field)
    return float(value)


def checked(commands, rover) -> list[dict]:
    """The commands as ``{"kind", <its two fields>, "duration_s"}``, or an InputError naming the field.

    Examples
    --------
    >>> import wits
    >>> rover = wits.rovers.get("m2020")
    >>> checked([{"kind": "turn", "angle_deg": -30.0, "rate_deg_s": 10.0},
    ...          {"kind": "drive", "distance_m": 2.0, "speed_mps": 0.04}], rover)[1]["duration_s"]
    50.0
    >>> checked([{"kind": "hop"}], rover)
    Traceback (most recent call last):
    ...
    wits.errors.InputError: commands[0].kind: must be 'turn' or 'drive', got 'hop'
    """
    if not isinstance(commands, (list, tuple)):
        raise InputError("must be a list of commands", field="commands")
    out = []
    for i, c in enumerate(commands):
        where = f"commands[{i}]"
        if not isinstance(c, dict):
            raise InputError("must be an object", field=where)
        kind = c.get("kind")
        if kind not in KINDS:
            raise InputError(f"must be 'turn' or 'drive', got {kind!r}", field=f"{where}.kind")
        amount, rate = KINDS[kind]
        if amount not in c:
            raise InputError("is required", field=f"{where}.{amount}")
        value = _number(c[amount], f"{where}.{amount}")
        speed = c.get(rate, getattr(rover, ROVER_DEFAULTS[rate], None))
        if speed is None:
            raise InputError(f"is required (the rover has no {ROVER_DEFAULTS[rate]})", field=f"{where}.{rate}")
        speed = _number(speed, f"{where}.{rate}", positive=True)
        out.append({"kind": kind, amount: value, rate: speed, "duration_s": abs(value) / speed})
    return out
