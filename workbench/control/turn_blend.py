"""The turn follower's per-step products, compiled with numba (``TurnFollower.apply``).

With the scheduled designs stacked as rows h_d = (K_d, P_d) (state gain and preview gains)
and z = (x, w), x the extended state and w the path curvature previewed at distances
s + v t_k along the track, the responses are r_d = h_d . z; w is the track's curvature
interpolated linearly between its nodes and held beyond its ends (``numpy.interp``'s
arithmetic: with s_j <= s < s_(j+1), kappa_j + slope (s - s_j))."""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray


@njit(cache=True)
def _interp(xp: NDArray[np.float64], fp: NDArray[np.float64], x: float, start: int
            ) -> tuple[float, int]:
    """(fp at x by linear interpolation, held beyond the ends; the node index j with
    xp[j] <= x, searched forwards from ``start``, for the next, larger x)."""
    n = xp.shape[0]
    if x >= xp[n - 1]:
        return fp[n - 1], start
    if x <= xp[0]:
        return fp[0], start
    if math.isnan(x):
        return x, start
    j = start
    if xp[j] > x:
        j = 0
    while xp[j + 1] <= x:
        j += 1
    if x == xp[j]:
        return fp[j], j
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    return slope * (x - xp[j]) + fp[j], j


@njit(cache=True)
def blend_responses(stack: NDArray[np.float64], state: NDArray[np.float64], heading_error: float,
                    lateral_offset: float, integral: float, distance: float, speed: float,
                    preview_times: NDArray[np.float64], track_distance: NDArray[np.float64],
                    track_curvature: NDArray[np.float64]) -> NDArray[np.float64]:
    """r_d = h_d . z for every row of ``stack`` (module docstring), z = (``state``,
    heading error, lateral offset, integral, w_0 .. w_(m-1)) with w_k the track's curvature
    at ``distance`` + ``speed`` t_k."""
    n = state.shape[0]
    m = preview_times.shape[0]
    z = np.empty(n + 3 + m)
    z[:n] = state
    z[n] = heading_error
    z[n + 1] = lateral_offset
    z[n + 2] = integral
    j = 0
    for k in range(m):
        z[n + 3 + k], j = _interp(track_distance, track_curvature,
                                  distance + speed * preview_times[k], j)
    rows = stack.shape[0]
    out = np.empty(rows)
    for d in range(rows):
        total = 0.0
        for c in range(z.shape[0]):
            total += stack[d, c] * z[c]
        out[d] = total
    return out
