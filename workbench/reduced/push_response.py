"""The linear model's answer to a lateral push: roll and steer after a rectangular force pulse.

The linearised Whipple bicycle (Meijaard et al. 2007, ``workbench.reduced.whipple``) in state
form, x = (roll, steer, roll rate, steer rate), q = (phi, delta):

    x' = A x + B u,   A = [[0, I], [-M^-1 (g K0 + v^2 K2), -M^-1 v C1]],   B = [0; M^-1 f],

with u = 1 while the push acts and 0 after. A horizontal force F (N, towards the bicycle's
left, as ``workbench.loads.timed.LateralPush``) at a point (x_P, z_P) of the rear frame
(benchmark axes: y right, z down) does virtual power F_y v_Py with F_y = -F and, from the
nonholonomic yaw kinematics psi' = (v delta + c delta') cos(lam) / w (Meijaard 2007, eq. A 24
area), v_Py = y_R' + x_P psi' - z_P phi'. The generalised forces are therefore

    T_phi = F z_P,    T_delta = -F x_P mu,   mu = c cos(lam) / w.

The pulse is integrated exactly: during it, the matrix exponential of the augmented matrix
[[A, b], [0, 0]] (Van Loan 1978) gives x(t); after it, x(t) = e^{A (t - T)} x(T).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm

from ..core.errors import ModelError
from ..model.benchmark import BenchmarkParameters
from .whipple import linear_matrices


@dataclass(frozen=True)
class PushResponse:
    """Roll and steer (rad, benchmark signs: positive roll to the right) and their rates
    (rad/s) at ``times`` (s)."""

    times: NDArray[np.float64]
    roll: NDArray[np.float64]
    steer: NDArray[np.float64]
    roll_rate: NDArray[np.float64]
    steer_rate: NDArray[np.float64]

    @property
    def peak_roll(self) -> float:
        """The largest |roll| (rad) over ``times``."""
        return float(np.max(np.abs(self.roll)))


def centre_of_mass(p: BenchmarkParameters) -> tuple[float, float]:
    """(x_T, z_T) of the whole bicycle (m, benchmark axes; Meijaard 2007, eqs. A 3-A 5)."""
    m_t = p.mR + p.mB + p.mH + p.mF
    x_t = (p.xB * p.mB + p.xH * p.mH + p.w * p.mF) / m_t
    z_t = (-p.rR * p.mR + p.zB * p.mB + p.zH * p.mH - p.rF * p.mF) / m_t
    return x_t, z_t


def push_forces(p: BenchmarkParameters, force: float, point: tuple[float, float]
                ) -> NDArray[np.float64]:
    """(T_phi, T_delta) of a leftward force ``force`` (N) at the rear-frame ``point`` (x_P, z_P)
    (m, benchmark axes): T_phi = F z_P, T_delta = -F x_P c cos(lam) / w (module docstring)."""
    x_p, z_p = point
    mu = p.c * math.cos(p.lam) / p.w
    return np.array([force * z_p, -force * x_p * mu])


def state_matrices(p: BenchmarkParameters, speed: float
                   ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A (4 x 4) and M^-1 (2 x 2) of the linear model at ``speed`` (m/s)."""
    m = linear_matrices(p)
    m_inv = np.linalg.inv(m.M)
    stiffness = m.g * m.K0 + speed**2 * m.K2
    a = np.zeros((4, 4))
    a[:2, 2:] = np.eye(2)
    a[2:, :2] = -m_inv @ stiffness
    a[2:, 2:] = -m_inv @ (speed * m.C1)
    return a, m_inv


def push_response(p: BenchmarkParameters, speed: float, force: float, duration: float,
                  times: ArrayLike, *, point: tuple[float, float] | None = None
                  ) -> PushResponse:
    """Roll and steer of the linear model at ``speed`` after a leftward push of ``force`` N for
    ``duration`` s starting at t = 0 from upright straight running, at ``point`` (x_P, z_P)
    (default: the whole bicycle's centre of mass, where the GUI's push acts); see the module
    docstring for the equations."""
    for name, value in (("speed", speed), ("force", force), ("duration", duration)):
        if not math.isfinite(value):
            raise ModelError("must be a finite number", field=name, value=value)
    if duration <= 0:
        raise ModelError("must be positive", field="duration", value=duration)
    t = np.asarray(times, dtype=float)
    a, m_inv = state_matrices(p, speed)
    b = np.concatenate([np.zeros(2), m_inv @ push_forces(p, force, point or
                                                          centre_of_mass(p))])
    augmented = np.zeros((5, 5))
    augmented[:4, :4] = a
    augmented[:4, 4] = b
    end = expm(augmented * duration)[:4, 4]
    states = np.empty((t.size, 4))
    for k, tk in enumerate(t):
        if tk <= 0:
            states[k] = 0.0
        elif tk <= duration:
            states[k] = expm(augmented * tk)[:4, 4]
        else:
            states[k] = expm(a * (tk - duration)) @ end
    return PushResponse(times=t, roll=states[:, 0], steer=states[:, 1],
                        roll_rate=states[:, 2], steer_rate=states[:, 3])
