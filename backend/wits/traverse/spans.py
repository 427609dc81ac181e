"""Per-sample labels turned into the spans of path they cover (docs/design.md §6)."""
from __future__ import annotations

import numpy as np


def sample_bounds(s: np.ndarray) -> np.ndarray:
    """Edges of the stretch each sample covers: halfway to its neighbours.

    Examples
    --------
    >>> sample_bounds(np.array([0.0, 1.0, 3.0])).tolist()
    [0.0, 0.5, 2.0, 3.0]
    """
    mid = 0.5 * (s[1:] + s[:-1])
    return np.concatenate([s[:1], mid, s[-1:]])


def merge_spans(s: np.ndarray, labels: np.ndarray) -> list[tuple[float, float, object]]:
    """Merge equal neighbouring labels into ``(start_s, end_s, label)`` spans.

    The spans tile ``[s[0], s[-1]]`` without gaps or overlaps.

    Examples
    --------
    >>> merge_spans(np.array([0.0, 1.0, 2.0, 3.0]), np.array(["a", "a", "b", "b"]))
    [(0.0, 1.5, 'a'), (1.5, 3.0, 'b')]
    """
    if len(s) == 0:
        return []
    edges = sample_bounds(s)
    change = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(s)]])
    return [(float(edges[a]), float(edges[b]), labels[a].item()) for a, b in zip(starts, ends)]


def masked_spans(s: np.ndarray, mask: np.ndarray) -> list[tuple[float, float]]:
    """The spans where ``mask`` is true."""
    return [(a, b) for a, b, on in merge_spans(s, np.asarray(mask, dtype=bool)) if on]
