"""The local nearest-segment search of ``Track.project``, its window, and the track's
interpolation, compiled with numba (for ``rig_kernel`` and ``braking_kernel``).

For each segment i of the span, from vertex P_i along S_i = P_(i+1) - P_i, the nearest point
of the segment to X is P_i + t S_i with t = clamp((X - P_i) . S_i / |S_i|^2, 0, 1) and its
squared distance |X - P_i - t S_i|^2 (the window search's arithmetic, operation for
operation, so the answer is the same to the bit); the first smallest distance wins.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..core.kernel_cache import njit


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


@njit(cache=True)
def interp_nodes(xp: NDArray[np.float64], fp: NDArray[np.float64], x: float) -> float:
    """``track.interp_floats`` compiled (numpy.interp's arithmetic for one x,
    slope (x - xp_j) + fp_j; ``bisect_right``)."""
    n = xp.shape[0]
    if x >= xp[n - 1]:
        return fp[n - 1]
    if x <= xp[0]:
        return fp[0]
    if math.isnan(x):
        return x
    j = node_below(xp, x)  # x > xp[0] here, so bisect_right - 1 itself
    if x == xp[j]:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    return slope * (x - xp[j]) + fp[j]


@njit(cache=True)
def node_below(xp: NDArray[np.float64], x: float) -> int:
    """The node j with xp[j] <= x < xp[j + 1] (``bisect_right`` - 1), 0 below the first."""
    lo, hi = 0, xp.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if x < xp[mid]:
            hi = mid
        else:
            lo = mid + 1
    return max(lo - 1, 0)


@njit(cache=True)
def project_window(x: float, y: float, last: int, xs: NDArray[np.float64],
                   ys: NDArray[np.float64], segment_x: NDArray[np.float64],
                   segment_y: NDArray[np.float64], length2: NDArray[np.float64]
                   ) -> tuple[int, float, float, float]:
    """``Track.project``'s window search: (segment i, t, x - x_i, y - y_i) over the 60
    segments about ``last``, the whole track when the nearest lies on the window's edge."""
    n = segment_x.shape[0]
    lo, hi = max(last - 20, 0), min(last + 40, n)
    _, i, t, rel_x, rel_y = nearest_segment(x, y, xs, ys, segment_x, segment_y, length2, lo,
                                            hi - 1)
    if not (lo < i < hi - 1 or (lo == 0 and hi == n) or i == 0 or i == n - 1):
        _, i, t, rel_x, rel_y = nearest_segment(x, y, xs, ys, segment_x, segment_y, length2,
                                                0, n - 1)
    return i, t, rel_x, rel_y
