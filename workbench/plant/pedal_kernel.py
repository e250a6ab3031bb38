"""The jointed rider's pedal forces as leg joint torques, both legs in one compiled call
(numba), for ``loads.jointed_pedalling.JointedPedalling``.

The pedal-force table (``workbench.rider.pedal_forces``, paper §4.2) at a tabled power is a
Fourier series in crank angle theta per force component,
F(theta) = sum_k a_k cos(k theta) + b_k sin(k theta), its coefficients laid out
(a_z, b_z, a_x, b_x) as ``PedalForces.coefficients`` gives them; the left pedal is half a turn
later, harmonic k changing sign by (-1)^k. Scaled by s (``PedalForces.normalisation``), the
forces (F_x, F_z) act in the rear frame's x-z plane, F = R_frame (F_x, 0, F_z), and the crank
torque of a pedal at crank angle theta is L (cos theta F_x - sin theta F_z)
(``pedal_forces.pedal_torque``). Each leg pushes its pedal by the joint torques
tau = J_p^T F over its hip, knee and ankle dofs, J_p = J_v - [R o]x J_w the linear Jacobian of
the foot's pedal point (o its offset in the foot node, [J_w; J_v] the node's world Jacobian at
its origin: v_p = v + w x R o; virtual work, ``RiderConstraints.apply_pedal_force``); their
power is tau . q'_leg.

The same equations as ``PedalForces.at`` with ``RiderConstraints.apply_pedal_force``; the
sums run in a fixed order here (numpy's dot products and DART's point Jacobian round
differently), so the torques agree to rounding (``tests/loads/test_jointed_step.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..core.kernel_cache import njit


@njit(cache=True)
def apply_pedal_table(coefficients: NDArray[np.float64], crank_angle: float, scale: float,
                      crank_length: float, poses: NDArray[np.float64],
                      jacobians: NDArray[np.float64], dofs: NDArray[np.int64],
                      legs: NDArray[np.int64], offsets: NDArray[np.float64], frame: int,
                      qd: NDArray[np.float64], tau: NDArray[np.float64],
                      out: NDArray[np.float64]) -> None:
    """Add both legs' joint torques to ``tau`` (module docstring) and write ``out`` =
    (crank torque N m, the torques' power W, right F_x, F_z, left F_x, F_z in N); if any
    torque is not finite, ``tau`` is left as it was and the power is NaN.

    ``coefficients`` (4 n) the Fourier coefficients at the tabled power; ``poses`` and
    ``jacobians`` every body node's (``BodyReads``' layout, Jacobian columns the dofs
    ``dofs[k]``); ``legs`` one row a leg (right, left): (foot node, its five dofs hip 0-2,
    knee, ankle, and for each the column of that dof in the foot node's Jacobian);
    ``offsets`` the foot's pedal point in each foot node; ``frame`` the rear frame's node."""
    n = coefficients.shape[0] // 4
    right_x = right_z = left_x = left_z = 0.0
    for k in range(n):
        angle = crank_angle * k
        cos_k, sin_k = math.cos(angle), math.sin(angle)
        sign = 1.0 if k % 2 == 0 else -1.0
        z = coefficients[k] * cos_k + coefficients[n + k] * sin_k
        x = coefficients[2 * n + k] * cos_k + coefficients[3 * n + k] * sin_k
        right_x += x
        right_z += z
        left_x += sign * x
        left_z += sign * z
    right_x, right_z, left_x, left_z = (scale * right_x, scale * right_z, scale * left_x,
                                        scale * left_z)
    left_angle = crank_angle + math.pi
    out[0] = (crank_length * (math.cos(crank_angle) * right_x
                              - math.sin(crank_angle) * right_z)
              + crank_length * (math.cos(left_angle) * left_x - math.sin(left_angle) * left_z))
    out[2], out[3], out[4], out[5] = right_x, right_z, left_x, left_z
    rotation = poses[frame]
    torques = np.empty((legs.shape[0], 5))
    finite = math.isfinite(out[0])
    for leg in range(legs.shape[0]):
        fx, fz = (right_x, right_z) if leg == 0 else (left_x, left_z)
        f0 = rotation[0, 0] * fx + rotation[0, 2] * fz
        f1 = rotation[1, 0] * fx + rotation[1, 2] * fz
        f2 = rotation[2, 0] * fx + rotation[2, 2] * fz
        node = legs[leg, 0]
        pose, jac = poses[node], jacobians[node]
        o0, o1, o2 = offsets[leg, 0], offsets[leg, 1], offsets[leg, 2]
        r0 = pose[0, 0] * o0 + pose[0, 1] * o1 + pose[0, 2] * o2
        r1 = pose[1, 0] * o0 + pose[1, 1] * o1 + pose[1, 2] * o2
        r2 = pose[2, 0] * o0 + pose[2, 1] * o1 + pose[2, 2] * o2
        for j in range(5):
            dof, c = legs[leg, 1 + j], legs[leg, 6 + j]
            w0, w1, w2 = jac[0, c], jac[1, c], jac[2, c]
            torque = (f0 * (jac[3, c] - (r1 * w2 - r2 * w1))
                      + f1 * (jac[4, c] - (r2 * w0 - r0 * w2))
                      + f2 * (jac[5, c] - (r0 * w1 - r1 * w0)))
            torques[leg, j] = torque
            finite = finite and math.isfinite(torque)
    if not finite:
        out[1] = math.nan
        return
    power = 0.0
    for leg in range(legs.shape[0]):
        for j in range(5):
            dof = legs[leg, 1 + j]
            tau[dof] += torques[leg, j]
            power += torques[leg, j] * qd[dof]
    out[1] = power
