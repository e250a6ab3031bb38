"""Both wheels' knife-edge contacts on a flat road in one compiled call (numba).

The equations of ``contact.py`` (the rim point lowest along the road normal n,
p = c - r u with u = unit(n - (n.a) a); forward f = unit(a x n), lateral l = n x f, camber
asin(a . n); Meijaard 2007 §3 for flat ground) and the material point's velocity
v_c + w x (p - c), with (w, v_c) = J q' from the wheel node's world Jacobian
(``body_forces.body_twist``), written as ``readouts.PlantReadouts._wheel_contact`` writes
them on a ``FlatRoad`` (n = (0, 0, 1) taken through the same products): the same operations
in the same order, so the values are that method's to the bit. One row per wheel (rear,
front), its columns named below; ``BicyclePlant.wheel_contact_array`` caches the rows per
state and the tyre load (``loads.tyre_kernel``) reads them.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..core.kernel_cache import njit

POINT, NORMAL, FORWARD, LATERAL, VELOCITY = 0, 3, 6, 9, 12
"""Columns of the 3-vectors of a contact row (each three wide): the contact point, the road
normal, the wheel's forward and lateral directions, the material contact velocity."""
SPIN, CAMBER, PENETRATION = 15, 16, 17
"""Columns of the spin rate (rad/s), camber (rad) and penetration (m)."""
OMEGA, CENTRE = 18, 21
"""Columns of the wheel's angular velocity and of its centre (the node origin)."""
WIDTH = 24
"""Columns of a contact row."""


@njit(cache=True)
def fill_contact_row(row: NDArray[np.float64], px: float, py: float, pz: float, nx: float,
                     ny: float, nz: float, ax: float, ay: float, az: float, ox: float,
                     oy: float, oz: float, vx: float, vy: float, vz: float, cx: float,
                     cy: float, cz: float, height: float) -> None:
    """One wheel's contact row from its contact point p, road normal n, wheel axis a, the
    wheel's angular velocity o and centre velocity v, centre c and the road height under p:
    point, normal, forward f = (a x n)/|a x n|, lateral n x f, contact-point velocity
    v + o x (p - c), spin o . a, camber asin(a . n), penetration (h - p_z) n_z, o and c
    (the flat-road and course-road kernels share it)."""
    dx, dy, dz = px - cx, py - cy, pz - cz
    fx, fy, fz = ay * nz - az * ny, az * nx - ax * nz, ax * ny - ay * nx
    norm = math.sqrt(fx * fx + fy * fy + fz * fz)
    fx, fy, fz = fx / norm, fy / norm, fz / norm
    row[0], row[1], row[2] = px, py, pz
    row[3], row[4], row[5] = nx, ny, nz
    row[6], row[7], row[8] = fx, fy, fz
    row[9], row[10], row[11] = ny * fz - nz * fy, nz * fx - nx * fz, nx * fy - ny * fx
    row[12] = vx + oy * dz - oz * dy
    row[13] = vy + oz * dx - ox * dz
    row[14] = vz + ox * dy - oy * dx
    row[15] = ox * ax + oy * ay + oz * az
    sine = ax * nx + ay * ny + az * nz
    sine = sine if sine < 1.0 else 1.0
    row[16] = math.asin(sine if sine > -1.0 else -1.0)
    row[17] = (height - pz) * nz
    row[18], row[19], row[20] = ox, oy, oz
    row[21], row[22], row[23] = cx, cy, cz


@njit(cache=True)
def flat_contact(pose: NDArray[np.float64], jacobian: NDArray[np.float64],
                  dofs: NDArray[np.int64], velocities: NDArray[np.float64], radius: float,
                  elevation: float, row: NDArray[np.float64]) -> None:
    """One wheel's contact row on the plane z = ``elevation`` (module docstring): ``pose``
    the wheel node's 4 x 4 world pose (axis a its second column, centre c its origin)."""
    ax, ay, az = pose[0, 1], pose[1, 1], pose[2, 1]
    cx, cy, cz = pose[0, 3], pose[1, 3], pose[2, 3]
    nx, ny, nz = 0.0, 0.0, 1.0
    dot = nx * ax + ny * ay + nz * az
    wx, wy, wz = nx - dot * ax, ny - dot * ay, nz - dot * az
    scale = radius / math.sqrt(wx * wx + wy * wy + wz * wz)
    px, py, pz = cx - scale * wx, cy - scale * wy, cz - scale * wz
    ox = oy = oz = vx = vy = vz = 0.0
    for c in range(dofs.shape[0]):
        rate = velocities[dofs[c]]
        ox += jacobian[0, c] * rate
        oy += jacobian[1, c] * rate
        oz += jacobian[2, c] * rate
        vx += jacobian[3, c] * rate
        vy += jacobian[4, c] * rate
        vz += jacobian[5, c] * rate
    fill_contact_row(row, px, py, pz, nx, ny, nz, ax, ay, az, ox, oy, oz, vx, vy, vz,
                     cx, cy, cz, elevation)


@njit(cache=True)
def flat_contacts(rear_pose: NDArray[np.float64], rear_jacobian: NDArray[np.float64],
                  rear_dofs: NDArray[np.int64], front_pose: NDArray[np.float64],
                  front_jacobian: NDArray[np.float64], front_dofs: NDArray[np.int64],
                  velocities: NDArray[np.float64], rear_radius: float, front_radius: float,
                  elevation: float, out: NDArray[np.float64]) -> None:
    """``out`` (2 x ``WIDTH``) <- the rear and front wheels' contact rows on the plane
    z = ``elevation`` (module docstring)."""
    flat_contact(rear_pose, rear_jacobian, rear_dofs, velocities, rear_radius, elevation,
                  out[0])
    flat_contact(front_pose, front_jacobian, front_dofs, velocities, front_radius,
                  elevation, out[1])
