"""One wheel's velocity-level rolling rows on a flat road, compiled with numba (the fast
stepper's ``constraints.RollingContacts.velocity_rows``).

The knife-edge contact (``contact.py``; Meijaard 2007 §3) on the road z = z0: the wheel's
axis a = R e_y, the rim direction u = w / |w| with w = e_z - a_z a, the contact point
p = c - r u. Its material point has the linear Jacobian J_p = J_v - [p - c]x J_w from the
wheel node's world Jacobian [J_w; J_v] at its centre c (v_p = v_c + w x (p - c)); the rows
are J_p (zero velocity of the material contact point) with the target velocities
(0, 0, -a d), d = p_z - z0 the contact's height error and a the Baumgarte rate.

The axis a is read from the Jacobian itself: the wheel's own joint turns it about its local
e_y last (the hub of a revolute joint, or the second axis of a flexible wheel's universal
joint), so the angular part of the Jacobian's last column is R e_y (the same bits as the
pose's column: R times a unit vector).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray


@njit(cache=True)
def flat_rolling_rows(jacobian: NDArray[np.float64], dofs: NDArray[np.int64],
                      centre_height: float, radius: float, elevation: float, rate: float,
                      first: int, rows: NDArray[np.float64], target: NDArray[np.float64]
                      ) -> float:
    """Write rows ``first``..``first + 2`` of ``rows`` and ``target`` for the wheel with
    world Jacobian ``jacobian`` (6 x k at its centre, the columns of the skeleton's dofs
    ``dofs``, the wheel's own spin last) and centre height c_z, and return the height
    error d (module docstring)."""
    spin = dofs.shape[0] - 1
    ax, ay, az = jacobian[0, spin], jacobian[1, spin], jacobian[2, spin]
    wx, wy, wz = -az * ax, -az * ay, 1.0 - az * az
    scale = -radius / math.sqrt(wx * wx + wy * wy + wz * wz)
    rx, ry, rz = wx * scale, wy * scale, wz * scale
    height = centre_height + rz - elevation
    target[first] = 0.0
    target[first + 1] = 0.0
    target[first + 2] = -rate * height
    for axis in range(3):
        for c in range(rows.shape[1]):
            rows[first + axis, c] = 0.0
    for c in range(dofs.shape[0]):
        column = dofs[c]
        w0, w1, w2 = jacobian[0, c], jacobian[1, c], jacobian[2, c]
        rows[first, column] = jacobian[3, c] - (ry * w2 - rz * w1)
        rows[first + 1, column] = jacobian[4, c] - (rz * w0 - rx * w2)
        rows[first + 2, column] = jacobian[5, c] - (rx * w1 - ry * w0)
    return height
