"""The fast stepper's linear solve, compiled with numba: assemble and solve

    [ M  -A^T ] [ q'+ ]   [ M q' + dt (tau - h) ]
    [ A   0   ] [ L   ] = [ v_target            ]

in one call (``steppers.FastStepper``). For the plant's small systems (17 unknowns rolling,
46 with the jointed rider) the cost of LAPACK's ``dgesv`` through scipy is mostly the call
(argument checks, a Fortran-order copy, OpenBLAS's dispatch), about 10-20 us a step against
2-10 us here with the assembly (and the four numpy calls it replaces) included. The
elimination is Gaussian with partial pivoting (row interchanges, as ``dgesv``'s LU: Golub
and Van Loan, Matrix Computations, 4th ed., algorithm 3.4.1); it differs from LAPACK's
blocked LU only in the order of the sums (rounding, ~1e-14 relative on these systems).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray


@njit(cache=True)
def lu_solve_in_place(a: NDArray[np.float64], b: NDArray[np.float64]) -> int:
    """Solve a x = b by Gaussian elimination with partial pivoting; a is overwritten by its
    LU factors, b by x. Returns 0, or k + 1 if the k-th pivot is exactly zero (``dgesv``'s
    ``info``; b is then not a solution)."""
    n = a.shape[0]
    for k in range(n):
        pivot = k
        largest = abs(a[k, k])
        for i in range(k + 1, n):
            value = abs(a[i, k])
            if value > largest:
                largest = value
                pivot = i
        if largest == 0.0:
            return k + 1
        if pivot != k:
            for j in range(n):
                swap = a[k, j]
                a[k, j] = a[pivot, j]
                a[pivot, j] = swap
            swap = b[k]
            b[k] = b[pivot]
            b[pivot] = swap
        inverse = 1.0 / a[k, k]
        for i in range(k + 1, n):
            factor = a[i, k] * inverse
            if factor != 0.0:
                a[i, k] = factor
                for j in range(k + 1, n):
                    a[i, j] -= factor * a[k, j]
                b[i] -= factor * b[k]
    for i in range(n - 1, -1, -1):
        total = b[i]
        for j in range(i + 1, n):
            total -= a[i, j] * b[j]
        b[i] = total / a[i, i]
    return 0


@njit(cache=True)
def solve_velocity_step(mass: NDArray[np.float64], rows: NDArray[np.float64],
                        target: NDArray[np.float64], force: NDArray[np.float64],
                        bias: NDArray[np.float64], qd: NDArray[np.float64], dt: float,
                        work: NDArray[np.float64], solution: NDArray[np.float64]) -> int:
    """Assemble the system of the module docstring in ``work`` ((n + m) x (n + m)) and
    ``solution`` (n + m) from M (``mass``), A (``rows``, m x n), v_target, tau (``force``),
    h (``bias``, DART's Coriolis and gravity forces) and q', and solve it in place:
    ``solution`` becomes (q'+, L). Returns ``lu_solve_in_place``'s info."""
    n = mass.shape[0]
    m = rows.shape[0]
    for i in range(n):
        momentum = 0.0
        for j in range(n):
            value = mass[i, j]
            work[i, j] = value
            momentum += value * qd[j]
        solution[i] = momentum + dt * (force[i] - bias[i])
        for j in range(m):
            work[i, n + j] = -rows[j, i]
    for i in range(m):
        for j in range(n):
            work[n + i, j] = rows[i, j]
        for j in range(m):
            work[n + i, n + j] = 0.0
        solution[n + i] = target[i]
    return lu_solve_in_place(work, solution)
