"""The compiled inner loop of :class:`~wits.traverse.hazards.HazardIndex`: footprint margins of samples
against the candidate hazards of their stretch of path (docs/design.md §6).

Apart from ``hazards.py`` so that reading hazards (the client, the API's payloads) never loads numba.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

JIT = dict(cache=True, nogil=True, error_model="numpy")


@nb.njit(**JIT)
def stretch_margins(px, py, sin_h, cos_h, starts, cand_starts, cands, hx, hy, hr, fx0, fx1, fy, best, which):
    """For every sample of stretch ``c`` (samples ``starts[c]:starts[c+1]``), the smallest margin over the
    hazards ``cands[cand_starts[c]:cand_starts[c+1]]`` and which hazard gives it (ties: the lowest index).

    The margin is the distance from a hazard centre to the footprint rectangle ``[fx0, fx1] x [-fy, fy]``
    in the body frame (0 inside), minus the radius; +inf and -1 where a stretch has no candidates.
    """
    mid, half = 0.5 * (fx0 + fx1), 0.5 * (fx1 - fx0)
    for c in range(starts.size - 1):
        for s in range(starts[c], starts[c + 1]):
            b, w = np.inf, -1
            for t in range(cand_starts[c], cand_starts[c + 1]):
                h = cands[t]
                dx, dy = hx[h] - px[s], hy[h] - py[s]
                ahead = dx * sin_h[s] + dy * cos_h[s]
                left = -dx * cos_h[s] + dy * sin_h[s]
                qx = max(abs(ahead - mid) - half, 0.0)
                qy = max(abs(left) - fy, 0.0)
                m = math.hypot(qx, qy) - hr[h]
                if m < b or (m == b and h < w):
                    b, w = m, h
            best[s], which[s] = b, w
