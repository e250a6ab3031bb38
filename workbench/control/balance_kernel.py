"""The upright balance (``BalanceController.world_torque``, paper §3.5) and the step steer
(``StepSteerLoad``, paper §6.5) compiled (numba), for the road rig's one-call step
(``rig_kernel``): the per-load path's arithmetic, operation for operation, so the steer
torque is the loads' to the bit.

- The roll rate: ``plant.euler_kernel.euler_roll_rate`` (numpy.linalg.solve's arithmetic
  on this machine), as the plant's ``roll_rate`` readout computes it.
- The balance torque T = -(T_ss - K(v) . (x - x_ss)) in world sign (benchmark steer and
  steer rate negated), K(v) by ``numpy.interp`` on the design speeds (held beyond them,
  v at least the first), the dot product as OpenBLAS's ddot (fused multiply-adds from 0;
  ``BalanceController.world_torque`` calls ``balance_torque`` itself, so the two paths
  agree on any machine),
  x_ss and T_ss the linear model's steady turn at the roll reference
  (``controllers.steady_turn``: (g K0 + v^2 K2) (roll, steer) = (0, T)).
- The step steer's phases by the plant's time at the start of each step (to 1e-9 s), the
  servo T = -k (delta - delta_c(t)) - d delta' on the ramped command
  (``step_steer.SteerServo``), the balance before and after.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core.kernel_cache import njit
from ..loads.step_steer import SERVO_DAMPING, SERVO_STIFFNESS
from ..plant.euler_kernel import euler_roll_rate, fused_multiply_add

BALANCE, STEP_STEER = 1, 2
"""Steering modes of the kernel besides the turn follower (0)."""
BEFORE, SERVO, RELEASED = 0, 1, 2
"""The step steer's phases (``step_steer.PHASES``' order)."""
(TWO, G, K0_00, K0_01, K0_10, K0_11, K2_00, K2_01, K2_10, K2_11, START, ANGLE, RISE,
 END) = range(14)
"""Entries of the steering constants: 2.0 as data (Python's ``v**2`` is the C library's
pow), the linear model's g, K0 and K2 (Meijaard 2007, eq. 1), the step's start, angle
(rad, world sign), rise and end (start + rise + hold)."""


def balance_arrays(balance: Any, step_steer: Any = None
                   ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The kernel's data of a ``BalanceController`` and, if any, a ``StepSteerLoad``: the
    design speeds, the gains (4, speeds) and the steering constants (``TWO`` ... ``END``)."""
    m = balance.matrices
    timing = (0.0,) * 4 if step_steer is None else (
        step_steer.servo.start, step_steer.servo.angle, step_steer.servo.rise,
        step_steer.end)
    constants = np.array([2.0, m.g, *np.ravel(m.K0), *np.ravel(m.K2), *timing], dtype=float)
    return (np.array(balance.speeds, dtype=float),
            np.ascontiguousarray(balance.gain_table.T, dtype=float), constants)


@njit(cache=True)
def balance_torque(speed: float, roll: float, steer: float, roll_rate: float,
                   steer_rate: float, roll_reference: float, speeds: NDArray[np.float64],
                   gains: NDArray[np.float64], c: NDArray[np.float64]) -> float:
    """``BalanceController.world_torque`` (module docstring): world-sign steer torque from
    world-frame readouts, ``gains`` (4, speeds) the design's K by row."""
    lowest = speeds[0]
    v = lowest if lowest > speed else speed  # Python's max(speed, lowest)
    v2 = v ** c[TWO]
    g = c[G]
    s00, s01 = g * c[K0_00] + v2 * c[K2_00], g * c[K0_01] + v2 * c[K2_01]
    s10, s11 = g * c[K0_10] + v2 * c[K2_10], g * c[K0_11] + v2 * c[K2_11]
    steer_ss = -s00 * roll_reference / s01
    torque_ss = s10 * roll_reference + s11 * steer_ss
    dot = 0.0
    dot = fused_multiply_add(np.interp(v, speeds, gains[0]), roll - roll_reference, dot)
    dot = fused_multiply_add(np.interp(v, speeds, gains[1]), -steer - steer_ss, dot)
    dot = fused_multiply_add(np.interp(v, speeds, gains[2]), roll_rate, dot)
    dot = fused_multiply_add(np.interp(v, speeds, gains[3]), -steer_rate, dot)
    return -(torque_ss - dot)


@njit(cache=True)
def steering_torque(mode: int, time: float, pose: NDArray[np.float64],
                    omega: NDArray[np.float64], speed: float, steer: float,
                    steer_rate: float, roll_reference: float, speeds: NDArray[np.float64],
                    gains: NDArray[np.float64], c: NDArray[np.float64]) -> tuple[float, int]:
    """The steer torque (world sign) of the balance or, with ``STEP_STEER``, of the step
    steer's phase at ``time`` (``StepSteerLoad.phase_at``), and that phase; ``pose`` the
    rear frame's (roll and yaw as ``rotations.yaw_roll_pitch``), ``omega`` its world
    angular velocity."""
    phase = BEFORE
    if mode == STEP_STEER and not time < c[START] - 1e-9:
        phase = SERVO if time < c[END] - 1e-9 else RELEASED
    if phase == SERVO:
        command = 0.0
        if not time <= c[START]:
            rise = c[RISE]
            fraction = 1.0
            if not rise <= 0.0:
                fraction = (time - c[START]) / rise
                fraction = 1.0 if 1.0 < fraction else fraction
            command = c[ANGLE] * fraction
        return -SERVO_STIFFNESS * (steer - command) - SERVO_DAMPING * steer_rate, phase
    r21 = pose[2, 1]
    r21 = r21 if r21 < 1.0 else 1.0  # Python's min(1.0, r21), then max(-1.0, .)
    roll = math.asin(r21 if r21 > -1.0 else -1.0)
    yaw = math.atan2(-pose[0, 1], pose[1, 1])
    roll_rate = euler_roll_rate(yaw, roll, omega[0], omega[1], omega[2])
    return balance_torque(speed, roll, steer, roll_rate, steer_rate, roll_reference, speeds,
                          gains, c), phase
