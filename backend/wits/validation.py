"""Input checks shared by the public functions: every failure names its field."""
from __future__ import annotations

import math

import numpy as np

from .errors import InputError


# Beyond this no planetary coordinate or height makes sense (Mars' circumference is
# 2.1e7 m); refusing it keeps squared distances far from float overflow.
MAX_COORDINATE = 1e9
NO_NUL = r"^[^\x00]*$"  # the pattern of every stored text: none holds a NUL (PostgreSQL's cannot; storage/values.py)


def finite_array(value, field: str, *, shape: tuple | None = None, ndim: int | None = None,
                 bound: float | None = None) -> np.ndarray:
    """``value`` as a float64 array, refusing non-numbers, NaN and infinities.

    Examples
    --------
    >>> finite_array([1, 2], "x").tolist()
    [1.0, 2.0]
    """
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise InputError("must be numbers (a regular array of them)", field=field) from None
    if shape is not None and arr.shape != shape:
        raise InputError(f"must have shape {shape}, got {arr.shape}", field=field)
    if ndim is not None and arr.ndim != ndim:
        raise InputError(f"must be {ndim}-dimensional, got shape {arr.shape}", field=field)
    if not np.isfinite(arr).all():
        bad = np.flatnonzero(~np.isfinite(arr.ravel()))[0]
        raise InputError(f"must be finite (element {int(bad)} is {arr.ravel()[bad]})", field=field)
    if bound is not None and arr.size and np.abs(arr).max() > bound:
        raise InputError(f"must be within ±{bound:g} (got {np.abs(arr).max():g})", field=field)
    return arr


def coordinates(value, field: str, **kwargs) -> np.ndarray:
    """World coordinates in metres: finite and within ±MAX_COORDINATE."""
    return finite_array(value, field, bound=MAX_COORDINATE, **kwargs)


def finite_float(value, field: str) -> float:
    """``value`` as a finite float."""
    try:
        out = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"must be a number, got {value!r}", field=field) from None
    if not math.isfinite(out):
        raise InputError(f"must be finite, got {out}", field=field)
    return out


def positive_float(value, field: str) -> float:
    """``value`` as a finite float > 0."""
    out = finite_float(value, field)
    if out <= 0:
        raise InputError(f"must be > 0, got {out:g}", field=field)
    return out
