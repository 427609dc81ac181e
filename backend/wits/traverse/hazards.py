"""Hazard zones and the footprint margin of docs/design.md §6, with a spatial index."""
from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ..errors import InputError
from ..validation import MAX_COORDINATE


class Hazard(BaseModel):
    """A hazard zone: a centre, an optional centre height, a radius and a comment.

    ``z`` left as None means "the terrain height at the centre".

    Examples
    --------
    >>> Hazard(x=10, y=5, radius=1.5, comment="boulder").radius
    1.5
    """

    model_config = ConfigDict(frozen=True, extra="ignore", allow_inf_nan=False)

    x: float = Field(ge=-MAX_COORDINATE, le=MAX_COORDINATE)
    y: float = Field(ge=-MAX_COORDINATE, le=MAX_COORDINATE)
    radius: float = Field(gt=0, le=MAX_COORDINATE)
    z: float | None = Field(default=None, ge=-MAX_COORDINATE, le=MAX_COORDINATE)
    comment: str = Field(default="", max_length=2000)

    def __init__(self, **data):
        # Constructed by hand, a bad hazard is a wits.InputError like any other bad input.
        try:
            super().__init__(**data)
        except ValidationError as exc:
            raise _input_error(exc) from None


def _input_error(exc: ValidationError) -> InputError:
    err = exc.errors()[0]
    return InputError(err["msg"], field=".".join(str(p) for p in err["loc"]) or "hazard")


def as_hazards(hazards) -> list[Hazard]:
    """Accept a sequence of Hazards or dicts; :class:`InputError` names ``hazards[i].field``."""
    if hazards is None:
        return []
    if isinstance(hazards, (str, bytes, dict)) or not hasattr(hazards, "__iter__"):
        raise InputError(f"must be a list of hazards, got {type(hazards).__name__}", field="hazards")
    out = []
    for i, h in enumerate(hazards):
        if isinstance(h, Hazard):
            out.append(h)
            continue
        if not isinstance(h, Mapping) or not all(isinstance(k, str) for k in h):
            raise InputError("must be a wits.Hazard or a mapping of its fields", field=f"hazards[{i}]")
        try:
            out.append(Hazard(**h))
        except InputError as exc:
            raise InputError(exc.message, field=f"hazards[{i}].{exc.field}") from None
    return out


class HazardIndex:
    """A k-d tree over hazard centres answering footprint margins.

    Parameters
    ----------
    x, y, radius : array_like
        Hazard centres and radii.

    Examples
    --------
    >>> idx = HazardIndex([0.0], [3.0], [1.0])
    >>> m, i = idx.margins(np.array([0.0]), np.array([0.0]), np.array([0.0]), (-1.0, 1.0, 0.5))
    >>> float(m[0]), int(i[0])
    (1.0, 0)
    """

    def __init__(self, x, y, radius):
        x = np.asarray(x, dtype=np.float64).ravel()
        y = np.asarray(y, dtype=np.float64).ravel()
        radius = np.asarray(radius, dtype=np.float64).ravel()
        self._size = x.size
        # The search bound grows with the largest radius in a tree, so a few
        # huge zones would make every query slow: they get a tree of their own
        # (recursively), and each tree's bound uses its own largest radius.
        small = radius <= 4.0 * np.median(radius) if radius.size else np.ones(0, dtype=bool)
        self._ids = np.flatnonzero(small)
        self._big = None
        if not small.all():
            big_ids = np.flatnonzero(~small)
            self._big = (big_ids, HazardIndex(x[big_ids], y[big_ids], radius[big_ids]))
        self.x, self.y, self.radius = x[small], y[small], radius[small]
        self.r_max = float(self.radius.max()) if self.radius.size else 0.0
        from scipy.spatial import cKDTree  # scipy.spatial costs 0.2 s to import: only once hazards are indexed

        self._tree = cKDTree(np.column_stack([self.x, self.y])) if self.x.size else None

    def __len__(self) -> int:
        return self._size

    def margins(self, px, py, heading_deg, footprint) -> tuple[np.ndarray, np.ndarray]:
        """Per sample: minimum margin over all hazards, and which hazard gives it.

        ``footprint`` is ``(x_min, x_max, y_half)`` in the body frame. The
        margin is the horizontal distance from a hazard centre to the rotated
        footprint rectangle (0 inside) minus the radius. Without hazards the
        margin is +inf and the index -1.
        """
        best, which = self._margins(px, py, heading_deg, footprint)
        which = np.where(which >= 0, self._ids[np.maximum(which, 0)] if self._ids.size else -1, -1)
        if self._big is not None:
            big_ids, big = self._big
            m2, w2 = big.margins(px, py, heading_deg, footprint)
            closer = m2 < best
            best = np.where(closer, m2, best)
            which = np.where(closer, big_ids[np.maximum(w2, 0)], which)
        return best, which

    def _margins(self, px, py, heading_deg, footprint):
        """Margins against this tree's own hazards (indices local to it)."""
        n = px.size
        best = np.full(n, np.inf)
        which = np.full(n, -1, dtype=np.int64)
        if self._tree is None or n == 0:
            return best, which
        fx0, fx1, fy = footprint
        reach = math.hypot(max(abs(fx0), abs(fx1)), fy)  # farthest footprint point from the origin
        h = np.radians(heading_deg)
        sh, ch = np.sin(h), np.cos(h)
        pts = np.column_stack([px, py])
        todo = np.arange(n)
        k = min(8, self.x.size)
        while todo.size:
            dist, idx = self._tree.query(pts[todo], k=k)
            dist, idx = dist.reshape(todo.size, k), idx.reshape(todo.size, k)
            m = self._rect_margin(px[todo, None], py[todo, None], sh[todo, None], ch[todo, None], idx,
                                  fx0, fx1, fy)
            j = np.argmin(m, axis=1)
            rows = np.arange(todo.size)
            best[todo], which[todo] = m[rows, j], idx[rows, j]
            if k == self.x.size:
                break
            # A hazard beyond the k-th nearest centre is at least this far off:
            bound = dist[:, -1] - reach - self.r_max
            todo = todo[best[todo] > bound]
            k = min(k * 4, self.x.size)
        return best, which

    def _rect_margin(self, px, py, sh, ch, idx, fx0, fx1, fy):
        dx = self.x[idx] - px
        dy = self.y[idx] - py
        fwd = dx * sh + dy * ch          # along the heading
        left = -dx * ch + dy * sh        # to the rover's left
        cx, hx = 0.5 * (fx0 + fx1), 0.5 * (fx1 - fx0)
        qx = np.maximum(np.abs(fwd - cx) - hx, 0.0)
        qy = np.maximum(np.abs(left) - fy, 0.0)
        return np.hypot(qx, qy) - self.radius[idx]
