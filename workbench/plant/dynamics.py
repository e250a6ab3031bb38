"""The plant's equations of motion: DART's M, h and Jacobians with the constraint rows.

Route 1 of ``shared/notes/dartpy.md``: the mass matrix M, the Coriolis-and-gravity vector h and
the constraint rows A q'' = b of every constraint (``constraints.Constraint``) give

    [ M  -A^T ] [ q'' ]   [ tau - h ]
    [ A   0   ] [ lam ] = [   b     ],

tau the generalised forces the loads applied this step plus the flex springs and dampers
-k q - d q' (paper §3.2-3.3); lam the constraint forces (the first six: the ground force on the
rear and the front wheel when rolling). Without constraints DART's own forward dynamics.
"""

from __future__ import annotations

from typing import Callable, Sequence

import dartpy as dart
import numpy as np
from numpy.typing import NDArray

from .body_reads import BodyReads
from .constraints import WHEELS, Constraint
from .rotations import rotation_vector_rate


class PlantDynamics:
    """The skeleton, its pending generalised forces ``tau`` and its constraints."""

    def __init__(self, skeleton: dart.dynamics.Skeleton,
                 springs: Sequence[tuple[int, float, float]], ball_dofs: Sequence[int],
                 constraints: Sequence[Constraint], contact_rows: int,
                 reads: BodyReads | None = None) -> None:
        self.skeleton = skeleton
        self.n = skeleton.getNumDofs()
        self.tau = np.zeros(self.n)
        """Generalised forces applied for the coming step (loads add to it; cleared after)."""
        self.springs = list(springs)
        self.ball_dofs = tuple(ball_dofs)
        self.constraints = list(constraints)
        self.contact_rows = contact_rows
        """Rows of the rolling contacts (the first constraint's 6, or 0)."""
        self.contact_force = {wheel: np.zeros(3) for wheel in WHEELS}
        """Ground force on each wheel (N, world axes) from the last solve."""
        self.positions: Callable[[], NDArray[np.float64]] = skeleton.getPositions
        self.velocities: Callable[[], NDArray[np.float64]] = skeleton.getVelocities
        """q and q' at the skeleton's state, read-only (the plant puts its per-state cached
        reads here: the status check of the last step has read them already)."""
        self.reads = reads if reads is not None and reads.exact_mass else None
        """The body reads whose mass matrix the fast stepper uses (``body_reads``), or None:
        DART's."""

    def spring_forces(self, q: NDArray[np.float64], qd: NDArray[np.float64]
                      ) -> NDArray[np.float64]:
        """Flex spring and damper torques -k q - d q' (paper §3.2-3.3)."""
        tau = np.zeros(self.n)
        for index, stiffness, damping in self.springs:
            tau[index] = -stiffness * q[index] - damping * qd[index]
        return tau

    def constraint_rows(self, qd: NDArray[np.float64], *, with_bias: bool = True
                        ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """All constraint rows A and biases b (A q'' = b), in the order of ``constraints``."""
        if not self.constraints:
            return np.zeros((0, self.n)), np.zeros(0)
        parts = [constraint.rows(qd, with_bias=with_bias) for constraint in self.constraints]
        return (np.concatenate([rows for rows, _ in parts]),
                np.concatenate([bias for _, bias in parts]))

    def accelerations(self, tau: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """q'' at the skeleton's state with the generalised forces ``tau`` (default: the
        pending ``tau``) plus the springs; stores the contact forces lam (module docstring)."""
        skel = self.skeleton
        q = skel.getPositions()
        qd = skel.getVelocities()
        force = (self.tau if tau is None else tau) + self.spring_forces(q, qd)
        if not self.constraints:
            skel.setForces(force)
            skel.computeForwardDynamics()
            return skel.getAccelerations()
        a, bias = self.constraint_rows(qd)
        mass = skel.getMassMatrix()
        h = skel.getCoriolisAndGravityForces()
        n, m = self.n, a.shape[0]
        kkt = np.zeros((n + m, n + m))
        kkt[:n, :n] = mass
        kkt[:n, n:] = -a.T
        kkt[n:, :n] = a
        solution = np.linalg.solve(kkt, np.concatenate([force - h, bias]))
        lam = solution[n:]
        for k, wheel in enumerate(WHEELS[:self.contact_rows // 3]):
            self.contact_force[wheel] = lam[3 * k:3 * k + 3]
        return solution[:n]

    def derivative(self, t: float, state: NDArray[np.float64]) -> NDArray[np.float64]:
        """(q', q'') of the state (q, q'): the free joint's rotation vector and every ball
        joint's move by ``rotation_vector_rate``."""
        n = self.n
        q, qd = state[:n], state[n:]
        self.skeleton.setPositions(q)
        self.skeleton.setVelocities(qd)
        qdd = self.accelerations()
        q_rate = qd.copy()
        q_rate[0:3] = rotation_vector_rate(q[0:3], qd[0:3])
        for first in self.ball_dofs:
            # A ball joint's velocities are its child's angular velocity in the child frame:
            # r' = J_r(r)^-1 w = J_l(-r)^-1 w.
            q_rate[first:first + 3] = rotation_vector_rate(-q[first:first + 3],
                                                           qd[first:first + 3])
        return np.concatenate([q_rate, qdd])
