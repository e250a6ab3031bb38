"""``CornerBraking.apply`` compiled (numba), for the road rig's one-call step
(``rig_kernel``): the same arithmetic, operation for operation, so the brakes' torques are
the load's to the bit.

The speed limit v_lim = sqrt(min over the next metres d of a / max(|kappa(s + d)|, 1e-9)
+ 2 b max(d - v t_lead, 0)) (``CornerBraking.limit_at``), the braking force
F = min(m k (v - v_lim), m b_max) above it, shared ``FRONT_SHARE`` / rest front and rear
as hub torques -F_i r tanh(omega / 0.5), and the coasting flag (``control.braking``).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..core.kernel_cache import njit
from .track_search import node_below, project_window
from .turn_blend import interp_forward

(TWO, LATERAL_LIMIT, DECELERATION, MAX_DECELERATION, BRAKE_GAIN, LEAD_TIME, TOTAL_MASS,
 FRONT_SHARE) = range(8)
"""Entries of ``brakes``: 2.0 as data (Python's ``v**2`` is the C library's pow), then the
braking's limits, gain, lead time, the plant's total mass and the front brake's share."""


@njit(cache=True)
def corner_braking(x: float, y: float, speed: float, segment: int, qd: NDArray[np.float64],
                   tau: NDArray[np.float64], joint_power: float, xs: NDArray[np.float64],
                   ys: NDArray[np.float64], segment_x: NDArray[np.float64],
                   segment_y: NDArray[np.float64], length2: NDArray[np.float64],
                   distances: NDArray[np.float64], curvatures: NDArray[np.float64],
                   radii: NDArray[np.float64], brakes: NDArray[np.float64], front_hub: int,
                   rear_hub: int) -> tuple[float, int, float, float, float]:
    """The track point again (``Track.project`` from ``segment``), the speed limit, the
    braking force and its hub torques added to ``tau`` (module docstring); returns (joint
    power with the brakes', the track's search start, the limit, the force, 1.0 while
    braking (the rider coasts) else 0.0)."""
    i, fraction, _, _ = project_window(x, y, segment, xs, ys, segment_x, segment_y, length2)
    distance = distances[i] + fraction * (distances[i + 1] - distances[i])
    deceleration = brakes[DECELERATION]
    lead = speed * brakes[LEAD_TIME]
    reach = speed ** brakes[TWO] / (2.0 * deceleration) + lead + 10.0
    planned = 2.0 * deceleration
    least = np.inf
    j = node_below(distances, distance)
    for step in range(int(math.ceil(reach)) if reach > 0.0 else 0):
        ahead = float(step)
        value, j = interp_forward(distances, curvatures, distance + ahead, j)
        curvature = abs(value)
        bend = brakes[LATERAL_LIMIT] / (curvature if curvature > 1e-9 else 1e-9)
        gap = ahead - lead
        value = bend + planned * (gap if gap > 0.0 else 0.0)
        if value < least:
            least = value
    limit = math.sqrt(least)
    excess = speed - limit
    mass = brakes[TOTAL_MASS]
    force = 0.0
    if excess > 0.0:
        force = mass * brakes[BRAKE_GAIN] * excess
        cap = mass * brakes[MAX_DECELERATION]
        force = cap if cap < force else force
    if force > 0.0:
        share = brakes[FRONT_SHARE]
        for hub, part, radius in ((front_hub, share, radii[1]),
                                  (rear_hub, 1.0 - share, radii[0])):
            torque = -(part * force * radius) * math.tanh(qd[hub] / 0.5)
            tau[hub] += torque
            joint_power += torque * qd[hub]
    return joint_power, i, limit, force, 1.0 if excess > 0.0 else 0.0
