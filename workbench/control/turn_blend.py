"""The turn follower's control law, compiled with numba (``TurnFollower.apply``).

With the scheduled designs stacked as rows h_d = (K_d, P_d) (state gain and preview gains)
and z = (x, w), x the extended state and w the path curvature previewed at distances
s + v t_k along the track, the responses are r_d = h_d . z; w is the track's curvature
interpolated linearly between its nodes and held beyond its ends (``numpy.interp``'s
arithmetic: with s_j <= s < s_(j+1), kappa_j + slope (s - s_j)). The reduced state x comes
from the plant's positions and rates and the tyre lags with
``linearisation.steady_turn.TurnLinearisation.reduced_state``'s arithmetic, operation for
operation (``reduced_state_into``: R = exp([r]x) = I + a K + b K^2 of the free joint's
rotation vector, the heading frame T = Ry(-slope) Rz(-yaw), roll and pitch of T R, the
angular velocity and hub velocity in T's axes, the joints, the lags), and the torque is
T = sum_d w_d (c_d - r_d) with the designs' constants c_d and bilinear weights w_d
(``follower_torque``): the same operations in the same order as the Python they replaced,
so the torque is theirs to the bit."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..core.kernel_cache import njit
from .track_search import node_below


@njit(cache=True)
def interp_forward(xp: NDArray[np.float64], fp: NDArray[np.float64], x: float, start: int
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
    j = node_below(track_distance, distance)  # the walk's own start, found by bisection
    for k in range(m):
        z[n + 3 + k], j = interp_forward(track_distance, track_curvature,
                                         distance + speed * preview_times[k], j)
    rows = stack.shape[0]
    out = np.empty(rows)
    for d in range(rows):
        total = 0.0
        for c in range(z.shape[0]):
            total += stack[d, c] * z[c]
        out[d] = total
    return out


@njit(cache=True)
def reduced_state_into(q: NDArray[np.float64], qd: NDArray[np.float64],
                       position_index: NDArray[np.int64], rate_index: NDArray[np.int64],
                       lags: NDArray[np.float64], ground_height: float, road_grade: float,
                       out: NDArray[np.float64]) -> float:
    """``out`` <- the reduced state of (q, q') (module docstring: ``reduced_state``'s
    equations); returns the yaw."""
    x, y, z = q[0], q[1], q[2]
    t2 = x * x + y * y + z * z
    t = math.sqrt(t2)
    if t < 1e-9:
        a, b = 1.0, 0.0
    else:
        a, b = math.sin(t) / t, (1.0 - math.cos(t)) / t2
    r01 = -a * z + b * x * y
    r11 = 1.0 + b * (y * y - t2)
    r20, r21 = -a * y + b * x * z, a * x + b * y * z
    r00, r10 = 1.0 + b * (x * x - t2), a * z + b * x * y
    r02, r12, r22 = a * y + b * x * z, -a * x + b * y * z, 1.0 + b * (z * z - t2)
    yaw = math.atan2(-r01, r11)
    cy, sy = math.cos(yaw), math.sin(yaw)
    slope = math.atan(road_grade)
    cp, sp = math.cos(slope), math.sin(slope)
    t20, t21, t22 = -sp * cy, -sp * sy, cp
    m20 = t20 * r00 + t21 * r10 + t22 * r20
    m21 = t20 * r01 + t21 * r11 + t22 * r21
    m22 = t20 * r02 + t21 * r12 + t22 * r22
    sine = m21 if m21 < 1.0 else 1.0
    out[0] = math.asin(sine if sine > -1.0 else -1.0)
    out[1] = math.atan2(-m20, m22)
    out[2] = (q[5] - ground_height) * cp
    k = 3
    for index in position_index:
        out[k] = q[index]
        k += 1
    for first in (0, 3):
        v0, v1, v2 = qd[first], qd[first + 1], qd[first + 2]
        out[k] = cp * cy * v0 + cp * sy * v1 + sp * v2
        out[k + 1] = -sy * v0 + cy * v1
        out[k + 2] = t20 * v0 + t21 * v1 + t22 * v2
        k += 3
    for index in rate_index:
        out[k] = qd[index]
        k += 1
    for lag in lags:
        out[k] = lag
        k += 1
    return yaw


@njit(cache=True)
def follower_torque(q: NDArray[np.float64], qd: NDArray[np.float64],
                    position_index: NDArray[np.int64], rate_index: NDArray[np.int64],
                    lags: NDArray[np.float64], ground_height: float, road_grade: float,
                    path_heading: float, lateral_offset: float, integral: float,
                    distance: float, speed: float, preview_times: NDArray[np.float64],
                    track_distance: NDArray[np.float64], track_curvature: NDArray[np.float64],
                    stack: NDArray[np.float64], constants: NDArray[np.float64],
                    weights: NDArray[np.float64], rolls: NDArray[np.float64],
                    state: NDArray[np.float64]) -> tuple[float, float]:
    """(steer torque T, roll reference) of the blended designs: T = sum_d w_d (c_d - r_d),
    r_d = ``blend_responses`` at the reduced state (``reduced_state_into``, into
    ``state``), the heading error wrap(yaw - ``path_heading``), the lateral offset and its
    integral; the roll reference sum_d w_d phi_d (``rolls``)."""
    yaw = reduced_state_into(q, qd, position_index, rate_index, lags, ground_height,
                             road_grade, state)
    angle = yaw - path_heading
    responses = blend_responses(stack, state, math.atan2(math.sin(angle), math.cos(angle)),
                                lateral_offset, integral, distance, speed, preview_times,
                                track_distance, track_curvature)
    torque = 0.0
    roll_reference = 0.0
    for d in range(stack.shape[0]):
        torque += weights[d] * (constants[d] - responses[d])
        roll_reference += weights[d] * rolls[d]
    return torque, roll_reference


def index_array(dof: dict[str, int], names: list[str]) -> NDArray[np.int64]:
    """The skeleton dof indices of the joints ``names``."""
    return np.array([dof[name] for name in names], dtype=np.int64)
