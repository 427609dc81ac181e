"""The simulated poses as CSV: one row per path sample, one column per simulation column.

``wheel_z`` (n×6) becomes six columns ``wheel_z_left_front`` … ``wheel_z_right_rear``
(docs/design.md §3 wheel order); a missing value (no pose, no hazard) is an empty cell.
Floats are written with the shortest text that reads back to the same number.
"""
from __future__ import annotations

import csv
import io

import numpy as np

from ..errors import InputError
from .rows import BadRows, decode

WHEELS = ("left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear")
INTEGER_COLUMNS = {"flags", "leg", "nearest_hazard"}
TEXT_COLUMNS = {"hazard_class"}


def _column(values) -> np.ndarray:
    a = np.asarray(values)
    if a.dtype == object:  # JSON columns: None where the simulation had NaN
        a = np.asarray([np.nan if v is None else v for v in a.ravel()], dtype=float).reshape(a.shape)
    return a


def _sub_names(name: str, width: int) -> list[str]:
    if name == "wheel_z" and width == len(WHEELS):
        return [f"wheel_z_{w}" for w in WHEELS]
    return [f"{name}_{k}" for k in range(width)]


def _text(a: np.ndarray) -> list[str]:
    if a.dtype.kind == "f":
        return ["" if v != v else repr(v) for v in a.tolist()]  # v != v: NaN
    return [str(v) for v in a.tolist()]


def poses_csv(samples) -> str:
    """Simulation sample columns (``result.samples`` or the JSON ``samples``) as CSV text.

    Examples
    --------
    >>> print(poses_csv({"s": [0.0, 0.5], "pitch_deg": [1.25, None], "wheel_z": [[0.0] * 6, [1.0] * 6],
    ...                  "hazard_class": ["safe", "risky"]}).splitlines()[1])
    0.0,1.25,0.0,0.0,0.0,0.0,0.0,0.0,safe
    """
    names, cells = [], []
    for name, values in samples.items():
        a = _column(values)
        if a.ndim == 2:
            names += _sub_names(name, a.shape[1])
            cells += [_text(a[:, k]) for k in range(a.shape[1])]
        elif a.ndim == 1:
            names.append(name)
            cells.append(_text(a))
        else:
            raise InputError(f"sample column {name!r} has {a.ndim} dimensions", field="samples")
    if len({len(c) for c in cells}) > 1:
        raise InputError("sample columns differ in length", field="samples")
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\r\n")
    writer.writerow(names)
    writer.writerows(zip(*cells))
    return out.getvalue()


def read_poses_csv(data: bytes | str) -> dict[str, np.ndarray]:
    """Columns back from :func:`poses_csv`: floats (NaN for empty cells), integer flags, text classes.

    Examples
    --------
    >>> cols = read_poses_csv(poses_csv({"s": [0.0, 0.5], "z": [1.5, None], "flags": [0, 4]}))
    >>> cols["z"].tolist(), cols["flags"].tolist()
    ([1.5, nan], [0, 4])
    """
    text = decode(data, "poses CSV")
    reader = csv.reader(io.StringIO(text, newline=""))
    header = next(reader, [])
    rows = [r for r in reader if r]
    bad = BadRows("poses CSV")
    for i, row in enumerate(rows):
        if len(row) != len(header):
            bad.add(f"expected {len(header)} values, got {len(row)}", line=i + 2)
    bad.check()
    table = list(zip(*rows)) if rows else [()] * len(header)
    out: dict[str, np.ndarray] = {}
    for name, cells in zip(header, table):
        try:
            if name in TEXT_COLUMNS:
                out[name] = np.array(cells, dtype=str)
            elif name in INTEGER_COLUMNS:
                out[name] = np.array([int(c) for c in cells], dtype=np.int64)
            else:
                out[name] = np.array([float(c) if c else np.nan for c in cells], dtype=float)
        except ValueError as exc:
            raise InputError(f"column {name!r}: {exc}", field="file") from None
    wheels = [f"wheel_z_{w}" for w in WHEELS]
    if all(w in out for w in wheels):
        stacked = np.column_stack([out.pop(w) for w in wheels]) if rows else np.empty((0, 6))
        out["wheel_z"] = stacked
    return out
