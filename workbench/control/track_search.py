"""The local nearest-segment search of ``Track.project``, compiled with numba.

For each segment i of the span, from vertex P_i along S_i = P_(i+1) - P_i, the nearest point
of the segment to X is P_i + t S_i with t = clamp((X - P_i) . S_i / |S_i|^2, 0, 1) and its
squared distance |X - P_i - t S_i|^2 (the window search's arithmetic, operation for
operation, so the answer is the same to the bit); the first smallest distance wins.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray


@njit(cache=True)
def nearest_segment(x: float, y: float, xs: NDArray[np.float64], ys: NDArray[np.float64],
                    segment_x: NDArray[np.float64], segment_y: NDArray[np.float64],
                    length2: NDArray[np.float64], first: int, last: int
                    ) -> tuple[float, int, float, float, float]:
    """(smallest squared distance, its segment i, t, x - x_i, y - y_i) over the segments
    ``first`` to ``last`` (inclusive) of the polyline (module docstring)."""
    best = np.inf
    found = 0
    found_t = 0.0
    found_x = 0.0
    found_y = 0.0
    for i in range(first, last + 1):
        rel_x = x - xs[i]
        rel_y = y - ys[i]
        seg_x = segment_x[i]
        seg_y = segment_y[i]
        t = (rel_x * seg_x + rel_y * seg_y) / length2[i]
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
        gap_x = rel_x - t * seg_x
        gap_y = rel_y - t * seg_y
        d2 = gap_x * gap_x + gap_y * gap_y
        if d2 < best:
            best = d2
            found = i
            found_t = t
            found_x = rel_x
            found_y = rel_y
    return best, found, found_t, found_x, found_y
