"""A force on a body as generalised forces, compiled with numba (``apply_body_force``).

A force f (world axes) at a world point p of a body node with world Jacobian J = [J_w; J_v]
at its origin o (DART's 6 x k over the k dofs the node depends on, angular rows first) does the virtual work f . v_p with
v_p = J_v q' + (J_w q') x r, r = p - o, so its generalised force is

    tau = J_p^T f = J_v^T f + J_w^T (r x f)

(the principle of virtual work, e.g. Featherstone, Rigid Body Dynamics Algorithms, §2.9).
One compiled call adds it to the plant's pending tau: in numpy the same is a 6-vector, a
vector-matrix product and an add, three calls of a few microseconds each.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray


@njit(cache=True)
def add_body_force(tau: NDArray[np.float64], jacobian: NDArray[np.float64],
                   dofs: NDArray[np.int64], rx: float, ry: float, rz: float, fx: float,
                   fy: float, fz: float) -> None:
    """tau += J_v^T f + J_w^T (r x f) (module docstring), r = (rx, ry, rz) from the node's
    origin to the point, f = (fx, fy, fz), ``jacobian`` the node's 6 x k world Jacobian
    whose columns are the skeleton dofs ``dofs``."""
    mx = ry * fz - rz * fy
    my = rz * fx - rx * fz
    mz = rx * fy - ry * fx
    for c in range(dofs.shape[0]):
        tau[dofs[c]] += (mx * jacobian[0, c] + my * jacobian[1, c] + mz * jacobian[2, c]
                   + fx * jacobian[3, c] + fy * jacobian[4, c] + fz * jacobian[5, c])


def three_floats(vector: ArrayLike) -> tuple[float, float, float]:
    """A 3-vector (list, tuple or array of any shape with three entries) as floats."""
    if isinstance(vector, (list, tuple)) and len(vector) == 3:
        x, y, z = vector
        if isinstance(x, (int, float)) and isinstance(y, (int, float)) and isinstance(
                z, (int, float)):
            return float(x), float(y), float(z)
    x, y, z = np.asarray(vector, dtype=float).reshape(3).tolist()
    return x, y, z
