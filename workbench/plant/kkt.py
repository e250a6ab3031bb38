"""The fast stepper's linear solve, compiled with numba: solve

    [ M  -A^T ] [ q'+ ]   [ M q' + dt (tau - h) ]
    [ A   0   ] [ L   ] = [ v_target            ]

in one call (``steppers.FastStepper``), M symmetric positive definite (DART's mass
matrix), by the Schur complement of M (``solve_velocity_step``). For the plant's small
systems (17 unknowns rolling, 54 with the jointed rider) the cost of LAPACK's ``dgesv``
through scipy is mostly the call (argument checks, a Fortran-order copy, OpenBLAS's
dispatch) and, for 54 unknowns, an LU of the whole indefinite system: about 13 and 80 us
against a few and about 20 us here, with the right-hand side (four numpy calls before)
included. The result differs from ``dgesv``'s by rounding (~1e-14 relative on these
systems). ``lu_solve_in_place`` (Gaussian elimination with partial pivoting, Golub and Van
Loan, Matrix Computations, 4th ed., algorithm 3.4.1) is the general small solve.
``solve_tree_velocity_step`` solves the same system with M factored along the kinematic tree
(M = L^T L, Featherstone §6.5), for the jointed rider's many-body tree (29 dofs, 25 rows).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..core.kernel_cache import njit

PIVOT_TOLERANCE = 1e-13
"""A Cholesky pivot at or below this fraction of its diagonal entry counts as zero (a
dependent constraint row leaves ~1e-16 of it)."""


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
def _cholesky_in_place(a: NDArray[np.float64], size: int) -> int:
    """Lower Cholesky factor L (a = L L^T) of a's leading ``size`` x ``size`` block, written
    over its lower triangle; returns 0, or k + 1 if the k-th pivot is not above
    ``PIVOT_TOLERANCE`` of its diagonal entry (not positive definite to rounding)."""
    for j in range(size):
        total = a[j, j]
        floor = PIVOT_TOLERANCE * abs(total)
        for k in range(j):
            total -= a[j, k] * a[j, k]
        if not total > floor:
            return j + 1
        diagonal = math.sqrt(total)
        a[j, j] = diagonal
        for i in range(j + 1, size):
            value = a[i, j]
            for k in range(j):
                value -= a[i, k] * a[j, k]
            a[i, j] = value / diagonal
    return 0


@njit(cache=True)
def _cholesky_upper(mass: NDArray[np.float64], upper: NDArray[np.float64]) -> int:
    """``_cholesky_in_place`` of ``mass`` (from its lower triangle) with the factor stored
    transposed, ``upper[j, i]`` = L[i, j] (i >= j): column j of L is then a row, so the update
    of a column by the earlier ones runs along contiguous memory (vectorised) while each entry
    gets the same products subtracted in the same order as ``_cholesky_in_place`` (the same
    bits). Returns as it does."""
    n = mass.shape[0]
    for j in range(n):
        for i in range(j, n):
            upper[j, i] = mass[i, j]
    for j in range(n):
        for k in range(j):
            factor = upper[k, j]
            for i in range(j, n):
                upper[j, i] -= upper[k, i] * factor
        # upper[j, j] is now a[j, j] - sum L[j, k]^2 in the order of ``_cholesky_in_place``.
        total = upper[j, j]
        if not total > PIVOT_TOLERANCE * abs(mass[j, j]):
            return j + 1
        diagonal = math.sqrt(total)
        upper[j, j] = diagonal
        for i in range(j + 1, n):
            upper[j, i] = upper[j, i] / diagonal
    return 0


@njit(cache=True)
def _forward(lower: NDArray[np.float64], size: int, x: NDArray[np.float64]) -> None:
    """x <- L^-1 x (L the lower triangle of ``lower``'s leading block)."""
    for i in range(size):
        value = x[i]
        for k in range(i):
            value -= lower[i, k] * x[k]
        x[i] = value / lower[i, i]


@njit(cache=True)
def _backward(lower: NDArray[np.float64], size: int, x: NDArray[np.float64]) -> None:
    """x <- L^-T x."""
    for i in range(size - 1, -1, -1):
        x[i] /= lower[i, i]
        value = x[i]
        for k in range(i):
            x[k] -= lower[i, k] * value


@njit(cache=True)
def solve_velocity_step(mass: NDArray[np.float64], rows: NDArray[np.float64],
                        target: NDArray[np.float64], force: NDArray[np.float64],
                        bias: NDArray[np.float64], qd: NDArray[np.float64], dt: float,
                        factor: NDArray[np.float64], reduced: NDArray[np.float64],
                        schur: NDArray[np.float64], solution: NDArray[np.float64]) -> int:
    """Solve the system of the module docstring for ``solution`` = (q'+, L) from M
    (``mass``, n x n, symmetric positive definite), A (``rows``, m x n), v_target, tau
    (``force``), h (``bias``, DART's Coriolis and gravity forces) and q', by its Schur
    complement: with r = M q' + dt (tau - h), M = C C^T (Cholesky), Y = C^-1 A^T, z = C^-1 r,

        (Y^T Y) L = v_target - Y^T z,    q'+ = C^-T (z + Y L)

    (S = A M^-1 A^T = Y^T Y, Golub and Van Loan §4.2 and §12.1: about a third of the work
    of an LU of the whole (n + m) system). ``factor`` (n x n, C^T), ``reduced`` (n x m, Y)
    and ``schur`` (m x m) are work buffers. Returns 0, k + 1 if M's k-th Cholesky pivot is
    not positive, or n + k + 1 if S's is (dependent constraint rows): ``solution`` is then
    not a solution.

    The loops over the m right-hand sides of Y and over S's entries run along rows of C^T
    and Y (vectorised), each entry summing its products in the order of the dot-product form
    (the triangular solves of ``_forward``, S_cd = sum_j Y_jc Y_jd from j = 0): the same
    bits, a fraction of the time (the dot-product form waits on each addition in turn)."""
    n = mass.shape[0]
    m = rows.shape[0]
    z = solution[:n]
    for i in range(n):
        momentum = 0.0
        for j in range(n):
            momentum += mass[i, j] * qd[j]
        z[i] = momentum + dt * (force[i] - bias[i])
    info = _cholesky_upper(mass, factor)
    if info != 0:
        return info
    for i in range(n):  # z <- C^-1 z
        value = z[i]
        for k in range(i):
            value -= factor[k, i] * z[k]
        z[i] = value / factor[i, i]
    for i in range(n):  # Y <- C^-1 A^T, all m columns at once
        for c in range(m):
            reduced[i, c] = rows[c, i]
        for k in range(i):
            lower = factor[k, i]
            for c in range(m):
                reduced[i, c] -= lower * reduced[k, c]
        diagonal = factor[i, i]
        for c in range(m):
            reduced[i, c] = reduced[i, c] / diagonal
    impulse = solution[n:]
    for c in range(m):
        impulse[c] = target[c]
        for d in range(c + 1):
            schur[c, d] = 0.0
    for j in range(n):
        zj = z[j]
        for c in range(m):
            yc = reduced[j, c]
            impulse[c] -= yc * zj
            for d in range(c + 1):
                schur[c, d] += yc * reduced[j, d]
    info = _cholesky_in_place(schur, m)
    if info != 0:
        return n + info
    _forward(schur, m, impulse)
    _backward(schur, m, impulse)
    for c in range(m):
        value = impulse[c]
        for j in range(n):
            z[j] += reduced[j, c] * value
    for i in range(n - 1, -1, -1):  # z <- C^-T z
        z[i] /= factor[i, i]
        value = z[i]
        for k in range(i):
            z[k] -= factor[k, i] * value
    return 0


@njit(cache=True)
def _ltl_in_place(mass: NDArray[np.float64], parents: NDArray[np.int64],
                  factor: NDArray[np.float64]) -> int:
    """M = L^T L, L lower triangular with the sparsity of the kinematic tree (no fill-in):
    Featherstone, Rigid Body Dynamics Algorithms, §6.5 (Table 6.3), ``parents[i]`` the dof
    before dof i on its path from the root (-1 at the root; every M[i, j] off that pattern
    is zero, as for any tree's joint-space inertia). L is written over ``factor``'s lower
    triangle. Returns 0, or k + 1 if the k-th pivot is not above ``PIVOT_TOLERANCE`` of M's
    diagonal entry."""
    n = mass.shape[0]
    for i in range(n):
        for j in range(i + 1):
            factor[i, j] = mass[i, j]
    for k in range(n - 1, -1, -1):
        total = factor[k, k]
        if not total > PIVOT_TOLERANCE * abs(mass[k, k]):
            return k + 1
        diagonal = math.sqrt(total)
        factor[k, k] = diagonal
        i = parents[k]
        while i >= 0:
            factor[k, i] /= diagonal
            i = parents[i]
        i = parents[k]
        while i >= 0:
            lower = factor[k, i]
            j = i
            while j >= 0:
                factor[i, j] -= lower * factor[k, j]
                j = parents[j]
            i = parents[i]
    return 0


@njit(cache=True)
def solve_tree_velocity_step(mass: NDArray[np.float64], parents: NDArray[np.int64],
                             rows: NDArray[np.float64], target: NDArray[np.float64],
                             force: NDArray[np.float64], bias: NDArray[np.float64],
                             qd: NDArray[np.float64], dt: float, factor: NDArray[np.float64],
                             reduced: NDArray[np.float64], schur: NDArray[np.float64],
                             solution: NDArray[np.float64]) -> int:
    """``solve_velocity_step`` with M = L^T L factored along the kinematic tree
    (``_ltl_in_place``: ``parents`` the dofs' tree) instead of C C^T: with r as there,
    Y = L^-T A^T, z = L^-T r,

        (Y^T Y) L_c = v_target - Y^T z,    q'+ = L^-1 (z + Y L_c)

    (S = A M^-1 A^T = Y^T Y since M^-1 = L^-1 L^-T). The factor has no fill-in and each
    triangular solve visits a dof's ancestors only, and a column of Y stays on the tree's
    paths to the bodies its row touches (the zeros are skipped in S): a fraction of the work
    for a many-body tree. The same system, solved to rounding (~1e-15 relative of
    ``solve_velocity_step``'s). Buffers and returns as ``solve_velocity_step``."""
    n = mass.shape[0]
    m = rows.shape[0]
    z = solution[:n]
    for i in range(n):
        momentum = 0.0
        for j in range(n):
            momentum += mass[i, j] * qd[j]
        z[i] = momentum + dt * (force[i] - bias[i])
    info = _ltl_in_place(mass, parents, factor)
    if info != 0:
        return info
    for i in range(n):
        for c in range(m):
            reduced[i, c] = rows[c, i]
    for i in range(n - 1, -1, -1):  # z <- L^-T z, Y <- L^-T A^T
        diagonal = factor[i, i]
        z[i] /= diagonal
        value = z[i]
        nonzero = False
        for c in range(m):
            reduced[i, c] = reduced[i, c] / diagonal
            nonzero = nonzero or reduced[i, c] != 0.0
        j = parents[i]
        while j >= 0:
            lower = factor[i, j]
            z[j] -= lower * value
            if nonzero:
                for c in range(m):
                    reduced[j, c] -= lower * reduced[i, c]
            j = parents[j]
    impulse = solution[n:]
    for c in range(m):
        impulse[c] = target[c]
        for d in range(c + 1):
            schur[c, d] = 0.0
    for j in range(n):
        zj = z[j]
        for c in range(m):
            yc = reduced[j, c]
            if yc != 0.0:
                impulse[c] -= yc * zj
                for d in range(c + 1):
                    schur[c, d] += yc * reduced[j, d]
    info = _cholesky_in_place(schur, m)
    if info != 0:
        return n + info
    _forward(schur, m, impulse)
    _backward(schur, m, impulse)
    for j in range(n):
        value = z[j]
        for c in range(m):
            value += reduced[j, c] * impulse[c]
        z[j] = value
    for i in range(n):  # z <- L^-1 z
        value = z[i]
        j = parents[i]
        while j >= 0:
            value -= factor[i, j] * z[j]
            j = parents[j]
        z[i] = value / factor[i, i]
    return 0
