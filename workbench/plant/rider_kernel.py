"""The jointed rider's velocity-level rows in one compiled call (numba), for the fast stepper.

``rider_loops.RiderConstraints.rows`` builds the rows of the rider's loop closures
(``rider_loops`` module docstring: feet on the pedals, knees in the legs' planes, the ankle
profile, hands on the bar, elbows in the arms' planes, the held lean) with one DART call per
point and numpy per row, about 1 ms a step. Here DART is read once per body node (its world
transform and its 6 x k world Jacobian at the node origin over the k dofs it depends on, rows
angular then linear, as DART orders them) and the rows are assembled from those:

- a material point p = R o + x (o its offset in the node, R, x the node's pose) has the linear
  Jacobian J_p = J_v - [R o]x J_w (v_p = v + w x r);
- coincidence rows: A = J_a - J_b, g = p_a - p_b;
- plane rows, e = R_F e_F fixed in a body F: A = e^T (J_a - J_b) + (e x d)^T J_w,F,
  g = e . d, d = p_a - p_b;
- ankle rows: q'_ankle - P'(theta + phase) q'_crank, g = q_ankle - (P(theta + phase) - P(phase)),
  P the periodic cubic spline of ``rider_loops.ANKLE_SPLINE`` evaluated as scipy's PPoly
  does (the same powers summed in the same order);
- the held lean: q'_lean, g = q_lean.

The targets are -a g (a the Baumgarte rate). Same rows as ``RiderConstraints.rows`` to
rounding (~1e-16 relative: J_p is formed here, not in DART).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..core.kernel_cache import njit


@njit(cache=True)
def _spline(breaks: NDArray[np.float64], coefficients: NDArray[np.float64], t: float,
            derivative: int) -> float:
    """P(t) (``derivative`` 0) or P'(t) (1) of a cubic piecewise polynomial with
    ``coefficients[k, i]`` of (t - breaks[i])^(3 - k) on [breaks[i], breaks[i + 1]), t inside
    the breaks (scipy.interpolate.PPoly's evaluation, ``_ppoly.evaluate_poly1``)."""
    last = breaks.shape[0] - 2
    low, high = 0, last
    while low < high:
        middle = (low + high + 1) // 2
        if breaks[middle] <= t:
            low = middle
        else:
            high = middle - 1
    s = t - breaks[low]
    order = coefficients.shape[0]
    total = 0.0
    power = 1.0
    for kp in range(order):
        prefactor = 1.0
        if derivative > 0:
            if kp < derivative:
                continue
            for k in range(kp, kp - derivative, -1):
                prefactor *= k
        total = total + coefficients[order - kp - 1, low] * power * prefactor
        if kp < order - 1 and kp >= derivative:
            power *= s
    return total


@njit(cache=True)
def rider_velocity_rows(poses: NDArray[np.float64], jacobians: NDArray[np.float64],
                        dofs: NDArray[np.int64], dof_counts: NDArray[np.int64],
                        point_node: NDArray[np.int64], point_offset: NDArray[np.float64],
                        coincident: NDArray[np.int64], plane: NDArray[np.int64],
                        plane_direction: NDArray[np.float64], ankle: NDArray[np.int64],
                        ankle_phase: NDArray[np.float64], crank_dof: int, lean: NDArray[np.int64],
                        q: NDArray[np.float64], breaks: NDArray[np.float64],
                        coefficients: NDArray[np.float64], rate: float,
                        points: NDArray[np.float64], point_jacobians: NDArray[np.float64],
                        rows: NDArray[np.float64], target: NDArray[np.float64]) -> float:
    """Fill ``rows`` (m x n) and ``target`` (-rate g) with the rider's rows (module docstring)
    and return max |g|.

    ``poses[k]`` (4 x 4) and ``jacobians[k]`` (6 x ``dof_counts[k]`` used) of body node k,
    the Jacobian's columns those of the skeleton's dofs ``dofs[k]``; point j on node
    ``point_node[j]`` at ``point_offset[j]``, pair p the points (2 p, 2 p + 1); ``coincident``
    rows (first row, pair); ``plane`` rows (row, pair, node F, node of J_w) with e_F in
    ``plane_direction``; ``ankle`` rows (row, ankle dof) with ``ankle_phase`` (phase, P(phase));
    ``crank_dof`` -1 without a crank joint; ``lean`` (row, dof) or empty; ``points``
    (count x 3) and ``point_jacobians`` (count x 3 x n) are work buffers."""
    m, n = rows.shape
    count = point_node.shape[0]
    for j in range(count):
        k = point_node[j]
        pose = poses[k]
        o0, o1, o2 = point_offset[j, 0], point_offset[j, 1], point_offset[j, 2]
        r0 = pose[0, 0] * o0 + pose[0, 1] * o1 + pose[0, 2] * o2
        r1 = pose[1, 0] * o0 + pose[1, 1] * o1 + pose[1, 2] * o2
        r2 = pose[2, 0] * o0 + pose[2, 1] * o1 + pose[2, 2] * o2
        points[j, 0] = r0 + pose[0, 3]
        points[j, 1] = r1 + pose[1, 3]
        points[j, 2] = r2 + pose[2, 3]
        jac = jacobians[k]
        for axis in range(3):
            for c in range(n):
                point_jacobians[j, axis, c] = 0.0
        for c in range(dof_counts[k]):
            column = dofs[k, c]
            w0, w1, w2 = jac[0, c], jac[1, c], jac[2, c]
            point_jacobians[j, 0, column] = jac[3, c] - (r1 * w2 - r2 * w1)
            point_jacobians[j, 1, column] = jac[4, c] - (r2 * w0 - r0 * w2)
            point_jacobians[j, 2, column] = jac[5, c] - (r0 * w1 - r1 * w0)
    for i in range(m):
        for c in range(n):
            rows[i, c] = 0.0
    worst = 0.0
    for entry in range(coincident.shape[0]):
        row, pair = coincident[entry, 0], coincident[entry, 1]
        a, b = 2 * pair, 2 * pair + 1
        for axis in range(3):
            for c in range(n):
                rows[row + axis, c] = point_jacobians[a, axis, c] - point_jacobians[b, axis, c]
            error = points[a, axis] - points[b, axis]
            target[row + axis] = -rate * error
            worst = max(worst, abs(error))
    for entry in range(plane.shape[0]):
        row, pair, frame, spin = plane[entry, 0], plane[entry, 1], plane[entry, 2], plane[entry, 3]
        a, b = 2 * pair, 2 * pair + 1
        pose = poses[frame]
        f0, f1, f2 = (plane_direction[entry, 0], plane_direction[entry, 1],
                      plane_direction[entry, 2])
        e0 = pose[0, 0] * f0 + pose[0, 1] * f1 + pose[0, 2] * f2
        e1 = pose[1, 0] * f0 + pose[1, 1] * f1 + pose[1, 2] * f2
        e2 = pose[2, 0] * f0 + pose[2, 1] * f1 + pose[2, 2] * f2
        d0 = points[a, 0] - points[b, 0]
        d1 = points[a, 1] - points[b, 1]
        d2 = points[a, 2] - points[b, 2]
        l0, l1, l2 = e1 * d2 - e2 * d1, e2 * d0 - e0 * d2, e0 * d1 - e1 * d0
        for c in range(n):
            rows[row, c] = (e0 * (point_jacobians[a, 0, c] - point_jacobians[b, 0, c])
                            + e1 * (point_jacobians[a, 1, c] - point_jacobians[b, 1, c])
                            + e2 * (point_jacobians[a, 2, c] - point_jacobians[b, 2, c]))
        jw = jacobians[spin]
        for c in range(dof_counts[spin]):
            rows[row, dofs[spin, c]] += l0 * jw[0, c] + l1 * jw[1, c] + l2 * jw[2, c]
        error = e0 * d0 + e1 * d1 + e2 * d2
        target[row] = -rate * error
        worst = max(worst, abs(error))
    theta = q[crank_dof] if crank_dof >= 0 else 0.0
    period = breaks[breaks.shape[0] - 1] - breaks[0]
    for entry in range(ankle.shape[0]):
        row, dof = ankle[entry, 0], ankle[entry, 1]
        angle = (theta + ankle_phase[entry, 0]) % period
        rows[row, dof] = 1.0
        if crank_dof >= 0:
            rows[row, crank_dof] = -_spline(breaks, coefficients, angle, 1)
        error = q[dof] - (_spline(breaks, coefficients, angle, 0) - ankle_phase[entry, 1])
        target[row] = -rate * error
        worst = max(worst, abs(error))
    for entry in range(lean.shape[0]):
        row, dof = lean[entry, 0], lean[entry, 1]
        rows[row, dof] = 1.0
        error = q[dof]
        target[row] = -rate * error
        worst = max(worst, abs(error))
    return worst
