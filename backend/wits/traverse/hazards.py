"""Hazard zones and the footprint margin of docs/design.md §6, with a spatial index."""
from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence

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


class FilledHazards(Sequence):
    """The hazards of a drive with every centre height known: a ``z`` left None becomes the terrain's
    height there (None off the terrain).

    The heights come from one vectorised query, and the centres and radii as arrays (``x``, ``y``,
    ``radius``, ``z``) for the index; a :class:`Hazard` whose height was filled in is built when it is
    first read, so that 10,000 hazards do not cost 10,000 copies before any is wanted.

    Examples
    --------
    >>> import wits
    >>> t = wits.Terrain.from_array(np.full((10, 10), 2.5), cell_size=1.0)
    >>> hz = FilledHazards([Hazard(x=5, y=5, radius=1), Hazard(x=50, y=5, radius=1, z=7.0)], t)
    >>> [h.z for h in hz], hz.z.tolist()
    ([2.5, 7.0], [2.5, 7.0])
    """

    def __init__(self, zones: list[Hazard], terrain):
        self._zones = list(zones)
        n = len(self._zones)
        self.x = np.fromiter((h.x for h in self._zones), dtype=np.float64, count=n)
        self.y = np.fromiter((h.y for h in self._zones), dtype=np.float64, count=n)
        self.radius = np.fromiter((h.radius for h in self._zones), dtype=np.float64, count=n)
        self.z = np.fromiter((np.nan if h.z is None else h.z for h in self._zones), dtype=np.float64, count=n)
        self._missing = np.isnan(self.z)
        if self._missing.any():
            self.z[self._missing] = terrain.height(self.x[self._missing], self.y[self._missing])
        self._built: list[Hazard | None] = [None] * n

    def __len__(self) -> int:
        return len(self._zones)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        i = range(len(self))[i]  # an IndexError like a list's, negative indices counted from the end
        if self._built[i] is None:
            h, z = self._zones[i], float(self.z[i])
            self._built[i] = h.model_copy(update={"z": z if np.isfinite(z) else None}) if self._missing[i] else h
        return self._built[i]

    def __eq__(self, other) -> bool:
        return isinstance(other, Sequence) and not isinstance(other, str) and list(self) == list(other)

    def __repr__(self) -> str:
        return repr(list(self))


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
        """Margins against this tree's own hazards (indices local to it), exactly.

        The samples are cut into short stretches of consecutive samples (a path's neighbours are close).
        Per stretch, the hazard whose centre is nearest the stretch's centre bounds every sample's margin
        from above; only hazards that could beat that bound are candidates (one ball query per stretch),
        and the compiled loop takes the minimum over them.
        """
        n = px.size
        best = np.full(n, np.inf)
        which = np.full(n, -1, dtype=np.int64)
        if self._tree is None or n == 0:
            return best, which
        fx0, fx1, fy = (float(v) for v in footprint)
        reach = math.hypot(max(abs(fx0), abs(fx1)), fy)  # farthest footprint point from the origin
        offset = max(0.0, fx0, -fx1)  # the origin's distance to the footprint (0 when inside it)
        px, py = np.ascontiguousarray(px, dtype=np.float64), np.ascontiguousarray(py, dtype=np.float64)
        starts = _stretches(px, py, max(reach, 1e-6))
        centre, rho = _centres(px, py, starts)
        d1, i1 = self._tree.query(centre, k=1)
        upper = d1 + rho + offset - self.radius[i1]  # no sample of the stretch has a larger margin
        ball = upper + rho + reach + self.r_max    # beyond it, no hazard can get under the bound
        found = self._tree.query_ball_point(centre, ball * (1 + 1e-12) + 1e-9)
        counts = np.fromiter(map(len, found), dtype=np.int64, count=len(found))
        cands = np.fromiter(itertools.chain.from_iterable(found), dtype=np.int64, count=int(counts.sum()))
        cand_starts = np.concatenate([[0], np.cumsum(counts)])
        h = np.radians(np.asarray(heading_deg, dtype=np.float64))
        from .margin_kernel import stretch_margins  # numba: loaded with the first hazard margins

        stretch_margins(px, py, np.sin(h), np.cos(h), starts, cand_starts, cands, self.x, self.y, self.radius,
                        fx0, fx1, fy, best, which)
        return best, which


def _stretches(px, py, length: float, most: int = 256) -> np.ndarray:
    """Where stretches of consecutive samples start (and ``n`` at the end): a new one every ``length``
    metres of chord along the samples, and at least every ``most`` samples."""
    n = px.size
    chord = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(px), np.diff(py)))])
    new = np.flatnonzero(np.diff(np.floor(chord / length)) != 0) + 1
    return np.unique(np.concatenate([np.arange(0, n, most), new, [n]])).astype(np.int64)


def _centres(px, py, starts):
    """Per stretch: the mean of its samples and the largest distance of a sample from it."""
    counts = np.diff(starts)
    first = starts[:-1]
    cx = np.add.reduceat(px, first) / counts
    cy = np.add.reduceat(py, first) / counts
    owner = np.repeat(np.arange(first.size), counts)
    rho = np.maximum.reduceat(np.hypot(px - cx[owner], py - cy[owner]), first)
    return np.column_stack([cx, cy]), rho
