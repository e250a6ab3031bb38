"""The rear frame's roll rate from its world angular velocity, compiled (numba), with the
arithmetic of ``numpy.linalg.solve`` on this machine's OpenBLAS (dgesv: getf2 and trsv),
so that the plant's ``roll_rate`` readout, the balance controller applied load by load and
the road rig's compiled step (``control.balance_kernel``) all compute it the same way on any
machine, and equal numpy's solve to the bit on this one.

roll' is the roll entry of e' = E^-1 omega, E = [[0, cos y, -sin y cos r], [0, sin y,
cos y cos r], [1, 0, sin r]] (``rotations.euler_rate_matrix``). dgesv pivots E's first
column on its third row with zero multipliers, the second on the larger of |sin y|,
|cos y| (the first on a tie): the multiplier l = a * (1 / p), U_22 = b - l u, the forward
step y - l w and the back step w - u x_2 each one rounding (OpenBLAS's gemv and axpy
kernels fuse the multiply-add), x_2 = z / U_22, roll' = (w - u x_2) / p. Checked against
numpy on 20 000 random states (tests/control/test_balance_step.py).
"""

from __future__ import annotations

import math

from numba import types
from numba.extending import intrinsic

from ..core.kernel_cache import njit


@intrinsic
def fused_multiply_add(typingctx, a, b, c):  # type: ignore[no-untyped-def]
    """a b + c rounded once (LLVM's fma: the CPU's instruction, or the C library's)."""
    signature = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, sig, args):  # type: ignore[no-untyped-def]
        return builder.fma(*args)

    return signature, codegen


@njit(cache=True)
def euler_roll_rate(yaw: float, roll: float, w0: float, w1: float, w2: float) -> float:
    """roll' from the rear frame's world angular velocity omega = (w0, w1, w2): the roll
    entry of E^-1 omega as numpy.linalg.solve computes it (module docstring)."""
    cy, sy = math.cos(yaw), math.sin(yaw)
    cr = math.cos(roll)
    pivot, other, u_pivot, u_other, y_pivot, y_other = sy, cy, cy * cr, -sy * cr, w1, w0
    if abs(cy) > abs(sy):
        pivot, other, u_pivot, u_other, y_pivot, y_other = cy, sy, -sy * cr, cy * cr, w0, w1
    multiplier = other * (1.0 / pivot)
    u22 = u_other - multiplier * u_pivot
    x2 = fused_multiply_add(-multiplier, y_pivot, y_other) / u22
    return fused_multiply_add(-u_pivot, x2, y_pivot) / pivot
