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
from numpy.typing import NDArray

from ..core.kernel_cache import njit
from .kkt import solve_velocity_step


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


@njit(cache=True)
def rolling_velocity_step(rear_jacobian: NDArray[np.float64], rear_dofs: NDArray[np.int64],
                          rear_height: float, front_jacobian: NDArray[np.float64],
                          front_dofs: NDArray[np.int64], front_height: float,
                          radii: NDArray[np.float64], elevation: float, rate: float,
                          drive: NDArray[np.int64], gear_ratio: float,
                          mass: NDArray[np.float64], force: NDArray[np.float64],
                          bias: NDArray[np.float64], qd: NDArray[np.float64], dt: float,
                          rows: NDArray[np.float64], target: NDArray[np.float64],
                          factor: NDArray[np.float64], reduced: NDArray[np.float64],
                          schur: NDArray[np.float64], solution: NDArray[np.float64],
                          out: NDArray[np.float64]) -> int:
    """The rolling plant's fast step in one call: both wheels' rows (``flat_rolling_rows``,
    rear rows 0-2, front 3-5, from each wheel node's world Jacobian and centre height), the
    crank's transmission row q'_hub - G q'_crank = 0 as row 6 where ``drive`` = (hub dof,
    crank dof) is not (-1, -1), then ``kkt.solve_velocity_step`` with DART's M and h: the
    functions ``FastStepper`` calls block by block, on the same arrays in the same order (the
    same bits). ``out[0]`` the largest contact height error (``FastStepper.drift``); returns
    the solve's pivot code."""
    drift = 0.0
    height = flat_rolling_rows(rear_jacobian, rear_dofs, rear_height, radii[0], elevation,
                               rate, 0, rows, target)
    if height > drift:
        drift = height
    elif -height > drift:
        drift = -height
    height = flat_rolling_rows(front_jacobian, front_dofs, front_height, radii[1], elevation,
                               rate, 3, rows, target)
    if height > drift:
        drift = height
    elif -height > drift:
        drift = -height
    if drive[0] >= 0:
        rows[6, drive[0]] = 1.0
        rows[6, drive[1]] = -gear_ratio
        target[6] = 0.0
    out[0] = drift
    return solve_velocity_step(mass, rows, target, force, bias, qd, dt, factor, reduced,
                               schur, solution)
