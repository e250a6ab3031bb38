"""Both tyres of ``tyres.TyreContactLoad`` in one compiled call (numba): from the plant's
contact rows (``plant.contact_kernel``) to each wheel's wrench about its centre and the
tyre forces' powers.

Per wheel, with f, l, n the contact's forward, lateral and normal directions, v the material
contact velocity, p the contact point, c the wheel centre and omega its angular velocity
(``TyreContactLoad.apply_for``'s equations, in its order): the kinematic inputs
V_slip = v . f, V_x = spin r + V_slip, V_y = v . l, d' = -v . n (paper §6.2, eq. 4); the
tyre's forces F (``components.tyre_kernel.tyre_forces_into``); the force
F_x f + F_y l + F_z n at p + e (e = a_f f + a_l l) and the torque M_z n, as the wrench about c
that ``BicyclePlant.apply_body_wrench`` sums: M = r x f + M_z n (r = p + e - c), F = f; the
powers rolling F . (omega x e), slip F . v - F_z v_n plus M_z n . omega, vertical F_z v_n.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..components.tyre_kernel import tyre_forces_into
from ..core.kernel_cache import njit

ROLLING_POWER, SLIP_POWER, VERTICAL_POWER, COUPLE_POWER, LATERAL_SLIP, TOUCHING = range(6)
"""Columns of a wheel's row of ``outputs`` (``tyre_pair``); the wrench is in ``wrenches``."""
SPIN_SIGN_SPEED = 0.1
"""Speed (m/s) of the spin sign's tanh(V_x / 0.1) (``TyreContactLoad``)."""


@njit(cache=True)
def tyre_pair(contacts: NDArray[np.float64], radii: NDArray[np.float64],
              parameters: NDArray[np.float64], states: NDArray[np.float64],
              slip_masses: NDArray[np.float64], spin_torques: NDArray[np.float64],
              static_loads: NDArray[np.float64], dt: float, forces: NDArray[np.float64],
              wrenches: NDArray[np.float64], outputs: NDArray[np.float64]) -> None:
    """Both wheels' tyres (module docstring): ``contacts`` the plant's 2 x ``WIDTH`` rows,
    ``parameters`` 2 x (``tyre_kernel.PARAMETERS``), ``states`` 2 x 2 lag states advanced in
    place, ``static_loads`` NaN for none; out: ``forces`` 2 x (``tyre_kernel.FORCE_FIELDS``),
    ``wrenches`` 2 x 6 (M_x, M_y, M_z, F_x, F_y, F_z about the centre), ``outputs`` 2 x 6
    (the powers, V_y, and 1.0 where the tyre touches the road, else 0.0 with no wrench)."""
    for k in range(2):
        row = contacts[k]
        radius = radii[k]
        vx, vy, vz = row[12], row[13], row[14]
        f0, f1, f2 = row[6], row[7], row[8]
        l0, l1, l2 = row[9], row[10], row[11]
        n0, n1, n2 = row[3], row[4], row[5]
        slip_forward = vx * f0 + vy * f1 + vz * f2
        travel = row[15] * radius + slip_forward
        v_lateral = vx * l0 + vy * l1 + vz * l2
        normal_velocity = vx * n0 + vy * n1 + vz * n2
        force_row = forces[k]
        states[k, 0], states[k, 1] = tyre_forces_into(
            parameters[k], states[k, 0], states[k, 1], travel, v_lateral, slip_forward,
            row[16], row[17], -normal_velocity, radius, math.tanh(travel / SPIN_SIGN_SPEED),
            dt, 0.5, slip_masses[k], spin_torques[k], static_loads[k], force_row)
        out = outputs[k]
        out[LATERAL_SLIP] = v_lateral
        fz = force_row[0]
        if fz <= 0.0:
            out[TOUCHING] = 0.0
            out[ROLLING_POWER] = out[SLIP_POWER] = out[VERTICAL_POWER] = 0.0
            out[COUPLE_POWER] = 0.0
            continue
        out[TOUCHING] = 1.0
        fx, fy = force_row[1], force_row[2]
        a_f, a_l = force_row[9], force_row[10]
        force0 = fx * f0 + fy * l0 + fz * n0
        force1 = fx * f1 + fy * l1 + fz * n1
        force2 = fx * f2 + fy * l2 + fz * n2
        e0, e1, e2 = a_f * f0 + a_l * l0, a_f * f1 + a_l * l1, a_f * f2 + a_l * l2
        rx = (row[0] + e0) - row[21]
        ry = (row[1] + e1) - row[22]
        rz = (row[2] + e2) - row[23]
        mz = force_row[5]
        wrench = wrenches[k]
        wrench[0] = ry * force2 - rz * force1 + mz * n0
        wrench[1] = rz * force0 - rx * force2 + mz * n1
        wrench[2] = rx * force1 - ry * force0 + mz * n2
        wrench[3], wrench[4], wrench[5] = force0, force1, force2
        w0, w1, w2 = row[18], row[19], row[20]
        c0, c1, c2 = w1 * e2 - w2 * e1, w2 * e0 - w0 * e2, w0 * e1 - w1 * e0
        out[ROLLING_POWER] = force0 * c0 + force1 * c1 + force2 * c2
        out[SLIP_POWER] = (force0 * vx + force1 * vy + force2 * vz) - fz * normal_velocity
        out[VERTICAL_POWER] = fz * normal_velocity
        out[COUPLE_POWER] = mz * (w0 * n0 + w1 * n1 + w2 * n2)


def empty_outputs() -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The (forces, wrenches, outputs) arrays ``tyre_pair`` fills."""
    return np.zeros((2, 14)), np.zeros((2, 6)), np.zeros((2, 6))
