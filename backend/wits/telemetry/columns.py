"""One drive's telemetry as columns (docs/telemetry.md; docs/loop contract C): float64, one row per
sample, time strictly increasing, every column under the name and in the unit of the table below.

The simulator (:mod:`wits.physics`) returns exactly such a dict, and every reader of a file (CSV,
JSON lines, ROS 2 bags) builds one, so one validation (:meth:`Telemetry.from_columns`) holds for all.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from ..errors import InputError

# docs/design.md §3.7 (wits.rover.geometry.WHEEL_NAMES; kept here so that reading a file loads no solver).
WHEELS = ("left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear")
REQUIRED = ("t_s", "x", "y", "heading_deg")
OPTIONAL = ("z", "roll_deg", "pitch_deg", "rocker_left_deg", "rocker_right_deg", "bogie_left_deg",
            "bogie_right_deg", *(f"wheel_rate_{w}_deg_s" for w in WHEELS), *(f"slip_{w}" for w in WHEELS))
COLUMNS = REQUIRED + OPTIONAL
UNITS = {"t_s": "s", "x": "m", "y": "m", "heading_deg": "deg", "z": "m",
         **{c: "deg" for c in OPTIONAL if c.endswith("_deg")},
         **{c: "deg/s" for c in OPTIONAL if c.startswith("wheel_rate_")},
         **{c: "1" for c in OPTIONAL if c.startswith("slip_")}}

MAX_ROWS = 500_000  # 14 hours at 10 Hz, 1.4 hours at 100 Hz: what one drive (one plan's execution) may hold


def _sample(i: int) -> str:
    return f"sample {i + 1}"


class Telemetry:
    """The columns of one drive, validated (build it with :meth:`from_columns`).

    Every column of :data:`COLUMNS` is there: one the source did not have is all NaN
    (:meth:`present` names those that have data). ``telemetry["x"]`` is a column (read-only).

    Examples
    --------
    >>> tel = Telemetry.from_columns({"t_s": [0, 1, 2], "x": [0, 3, 3], "y": [0, 4, 4],
    ...                               "heading_deg": [-10, 0, 370]})
    >>> len(tel), tel.duration_s, tel.distance_m, tel["heading_deg"].tolist(), tel.present()
    (3, 2.0, 5.0, [350.0, 0.0, 10.0], ['t_s', 'x', 'y', 'heading_deg'])
    """

    __slots__ = ("_columns",)

    def __init__(self, columns: dict[str, np.ndarray]):
        self._columns = columns  # checked by from_columns: use that

    @classmethod
    def from_columns(cls, columns: Mapping, where: Callable[[int], str] = _sample,
                     max_rows: int = MAX_ROWS) -> Telemetry:
        """Validate ``columns`` (name -> 1-D array-like) and hold them as float64.

        Refused (:class:`~wits.InputError` naming the column, or the sample ``where(i)`` names, e.g.
        ``"line 17: t_s"``): an unknown column, a required one missing (:data:`REQUIRED`), columns of
        different lengths, fewer than two samples or more than ``max_rows``, a value that is not a
        number, NaN in a required column, ±infinity anywhere, and a time that does not increase. A
        heading is taken modulo 360 into [0, 360) (docs/design.md §3.4); NaN in an optional column
        means "no value".
        """
        unknown = [name for name in columns if name not in COLUMNS]
        if unknown:
            raise InputError(f"unknown column {unknown[0]!r}; the columns are {', '.join(COLUMNS)} "
                             "(docs/telemetry.md)", field=str(unknown[0]))
        for name in REQUIRED:
            if name not in columns:
                raise InputError(f"the required column {name!r} is missing", field=name)
        out: dict[str, np.ndarray] = {}
        n = None
        for name in COLUMNS:
            if name not in columns:
                continue
            try:
                a = np.asarray(columns[name], dtype=np.float64)
            except (TypeError, ValueError):
                raise InputError(f"{name} must be numbers", field=name) from None
            if a.ndim != 1:
                raise InputError(f"{name} must be one value per sample (1-D), got shape {a.shape}", field=name)
            if n is None:
                n = len(a)
            elif len(a) != n:
                raise InputError(f"{name} has {len(a)} values, t_s has {n}", field=name)
            out[name] = a.copy() if a is columns[name] else a
        if n < 2:
            raise InputError(f"a drive needs at least two samples, got {n}", field="t_s")
        if n > max_rows:
            raise InputError(f"{n:,} samples is over the limit of {max_rows:,}", field="t_s")
        for name, a in out.items():
            bad = np.isinf(a) | (np.isnan(a) if name in REQUIRED else False)
            if bad.any():
                i = int(np.argmax(bad))
                raise InputError(f"{name} must be finite, got {a[i]}", field=f"{where(i)}: {name}")
        steps = np.diff(out["t_s"])
        if (steps <= 0).any():
            i = int(np.argmax(steps <= 0)) + 1
            raise InputError(f"time must increase: t_s {out['t_s'][i]!r} follows {out['t_s'][i - 1]!r}",
                             field=f"{where(i)}: t_s")
        heading = np.mod(out["heading_deg"], 360.0)
        heading[heading >= 360.0] = 0.0  # -1e-17 % 360 is 360.0 in floating point
        out["heading_deg"] = heading
        for name in COLUMNS:
            if name not in out:
                out[name] = np.full(n, np.nan)
            out[name].flags.writeable = False
        return cls(out)

    def __len__(self) -> int:
        return len(self._columns["t_s"])

    def __getitem__(self, name: str) -> np.ndarray:
        return self._columns[name]

    def present(self) -> list[str]:
        """The columns with at least one value (the required ones always), in the order of :data:`COLUMNS`."""
        return [c for c in COLUMNS if c in REQUIRED or not np.isnan(self._columns[c]).all()]

    def columns(self, only_present: bool = False) -> dict[str, np.ndarray]:
        """The columns by name (all of :data:`COLUMNS`, or only :meth:`present` ones)."""
        names = self.present() if only_present else COLUMNS
        return {c: self._columns[c] for c in names}

    @property
    def duration_s(self) -> float:
        """Seconds from the first sample to the last."""
        t = self._columns["t_s"]
        return float(t[-1] - t[0])

    @property
    def distance_m(self) -> float:
        """The horizontal distance driven: the sum of the steps between samples (metres)."""
        return float(np.hypot(np.diff(self._columns["x"]), np.diff(self._columns["y"])).sum())

    def __repr__(self) -> str:
        return f"Telemetry({len(self)} samples, {self.duration_s:g} s, {self.distance_m:.3f} m)"


def from_columns(columns: Mapping, **kwargs) -> Telemetry:
    """:meth:`Telemetry.from_columns` (the simulator's dict, or any mapping of columns)."""
    return Telemetry.from_columns(columns, **kwargs)
