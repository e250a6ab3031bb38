"""The plant's two steppers, objects with ``step(time)`` over a ``dynamics.PlantDynamics``.

- ``AccurateStepper`` (validation runs): the acceleration-level constraint system of
  ``dynamics`` integrated over each step by scipy's DOP853 (Dormand-Prince 8(5,3), explicit,
  variable step) with rtol 1e-10 and atol 1e-12, kept across steps while the applied forces
  do not change. It is exact: linearised, it is the Meijaard 2007 model to 1e-12, and the
  energy of the benchmark's Fig. 4 run drifts by ~1e-14 relative in 5 s.
- ``FastStepper`` (the live workbench): semi-implicit Euler with the constraints at velocity
  level, one linear solve a step with DART's M (compiled: ``kkt.py``). That is route 2 (velocity projection) of
  ``shared/notes/dartpy.md`` folded into the step: first order, energy drift ~5e-5 relative
  over 10 s at 1 ms.

Both raise ``numpy.linalg.LinAlgError`` on a singular constraint system; ``step`` returns a
reason string if the integration failed, else None.
"""

from __future__ import annotations

import math
from typing import Any

import dartpy as dart
import numpy as np
from numpy.typing import NDArray
from scipy.integrate import DOP853

from ..core.errors import ModelError
from .constraints import BAUMGARTE_RATE, WHEELS, RollingContacts, Transmission
from .dynamics import PlantDynamics
from .jointed_kernel import jointed_velocity_step
from .rolling_kernel import rolling_velocity_step
from .kkt import solve_tree_velocity_step, solve_velocity_step
from .rider_loops import ANKLE_BREAKS, ANKLE_COEFFICIENTS, RiderConstraints
from .road_surface import FlatRoad


class FastStepper:
    """One semi-implicit Euler step with the constraints at velocity level:

        [ M  -A^T ] [ q'+ ]   [ M q' + dt (tau - h) ]
        [ A   0   ] [ L   ] = [ v_target            ],

    A the constraint rows at the start of the step (``Constraint.velocity_rows``), v_target
    zero but for a Baumgarte pull on each position error, L the constraint impulses (contact
    force = L / dt); then R <- exp(omega dt) R, x <- x + v dt (DART's integratePositions).
    Rolling without slip holds exactly at each step's start configuration, so no
    constraint-velocity drift accumulates."""

    name = "fast"

    def __init__(self, dynamics: PlantDynamics, dt: float) -> None:
        self.dynamics = dynamics
        self.dt = dt
        n = dynamics.n
        ordered = ([c for c in dynamics.constraints if not c.velocity_last]
                   + [c for c in dynamics.constraints if c.velocity_last])
        self.m = sum(c.n_rows for c in ordered)
        self.rows = np.zeros((self.m, n))
        """A, filled in place by the constraints each step (row blocks in ``blocks``)."""
        self.target = np.zeros(self.m)
        self.blocks: list[tuple[Any, NDArray[np.float64], NDArray[np.float64]]] = []
        first = 0
        for constraint in ordered:
            last = first + constraint.n_rows
            self.blocks.append((constraint, self.rows[first:last], self.target[first:last]))
            first = last
        # Buffers of the hot path (no allocation there but DART's own arrays).
        self.factor = np.zeros((n, n))
        self.reduced = np.zeros((n, self.m))
        self.schur = np.zeros((self.m, self.m))
        self.solution = np.zeros(n + self.m)
        self.drift = 0.0
        """Largest constraint position error (m or rad) at the last step's start."""
        self.impulse: NDArray[np.float64] | None = None

    def reset(self) -> None:
        """Forget the last step (after a change of state)."""
        self.impulse = None

    def restart(self) -> None:
        """Nothing to restart (a change of gear is read at the next step)."""

    def step(self, time: float) -> str | None:
        """Advance the skeleton by ``dt`` with the pending ``dynamics.tau``."""
        dynamics = self.dynamics
        skel = dynamics.skeleton
        n = dynamics.n
        dt = self.dt
        force = dynamics.tau
        if self.m == 0 and not dynamics.springs:
            # DART's integrateVelocities is q' + q'' dt, the same arithmetic as reading q''
            # and setting q' + dt q'' (bit for bit), in one call instead of three.
            skel.setForces(force)
            skel.computeForwardDynamics()
            skel.integrateVelocities(dt)
            skel.integratePositions(dt)
            return None
        qd = dynamics.velocities()
        if dynamics.springs:
            force = force + dynamics.spring_forces(dynamics.positions(), qd)
        if self.m == 0:
            skel.setForces(force)
            skel.computeForwardDynamics()
            skel.setVelocities(qd + dt * skel.getAccelerations())
            skel.integratePositions(dt)
            return None
        drift = 0.0
        for constraint, rows, target in self.blocks:
            error = constraint.velocity_rows(qd, rows, target)
            if error > drift:
                drift = error
        self.drift = drift
        reads = dynamics.reads
        if reads is not None:  # M from the reads, factored along the tree
            reads.fresh()
            info = solve_tree_velocity_step(reads.mass_matrix(), reads.parents, self.rows,
                                            self.target, force,
                                            skel.getCoriolisAndGravityForces(), qd, dt,
                                            self.factor, self.reduced, self.schur,
                                            self.solution)
        else:
            info = solve_velocity_step(skel.getMassMatrix(), self.rows, self.target, force,
                                       skel.getCoriolisAndGravityForces(), qd, dt,
                                       self.factor, self.reduced, self.schur, self.solution)
        self.finish_step(info, self.solution[n:] if dynamics.contact_rows else self.impulse)
        return None

    def finish_step(self, info: int, impulse: NDArray[np.float64] | None) -> None:
        """End a step from its solve: raise where ``info`` reports a pivot that is not
        positive, else keep ``impulse`` and set the velocities q'+ (``solution[:n]``) and
        integrate the positions over ``dt``."""
        if info != 0:
            self.impulse = None
            raise np.linalg.LinAlgError(f"the mass matrix or the constraint rows' Schur "
                                        f"complement is not positive definite (pivot {info})")
        self.impulse = impulse
        skel = self.dynamics.skeleton
        skel.setVelocities(self.solution[:self.dynamics.n])
        skel.integratePositions(self.dt)

    def update_contact_forces(self) -> None:
        """Put the last step's contact impulses / dt into ``dynamics.contact_force``."""
        if self.impulse is not None:
            for k, wheel in enumerate(WHEELS[:self.dynamics.contact_rows // 3]):
                self.dynamics.contact_force[wheel] = self.impulse[3 * k:3 * k + 3] / self.dt


class JointedStepper(FastStepper):
    """``FastStepper`` for the jointed rider rolling on a flat road: the rolling rows, the
    rider's loop rows, the transmission row, M from the body reads and the solve in one
    compiled call (``jointed_kernel.jointed_velocity_step``: the same functions on the same
    arrays, so the same bits as ``FastStepper``'s block by block). Built by the plant where
    its constraints are exactly those three and its mass matrix is the reads' (``reads``);
    on another road it steps block by block."""

    def __init__(self, dynamics: PlantDynamics, dt: float, rolling: RollingContacts,
                 rider: RiderConstraints, transmission: Transmission) -> None:
        super().__init__(dynamics, dt)
        ordered = [constraint for constraint, _, _ in self.blocks]
        reads = dynamics.reads
        if (len(ordered) != 3 or ordered[0] is not rolling or ordered[2] is not transmission
                or getattr(ordered[1], "rider", None) is not rider or reads is None
                or dynamics.springs):
            raise ModelError("the compiled jointed step needs exactly the rolling, rider and "
                             "transmission rows, the reads' mass matrix and no springs",
                             field="stepper", value=[type(c).__name__ for c in ordered])
        self.reads = reads
        self.rolling = rolling
        self.rider = rider
        self.transmission = transmission
        self.wheels = np.array(rolling.indices, dtype=np.int64)
        self.radii = np.array([radius for _, _, radius, _ in rolling.nodes])
        self.drive = np.array([transmission.hub_dof, transmission.crank_dof], dtype=np.int64)
        points = rider.row_tables[0].shape[0]
        self.points = np.zeros((points, 3))
        self.point_jacobians = np.zeros((points, 3, dynamics.n))
        self.out = np.zeros(1)
        self.mass_data = (reads.dofs, reads.counts, reads.masses, reads.centres,
                          reads.inertias, reads.work, reads.mass, reads.parents, self.wheels,
                          self.radii)
        self.row_data = (BAUMGARTE_RATE, rider.row_tables, rider.n_rows, self.drive)
        self.rider_data = (ANKLE_BREAKS, ANKLE_COEFFICIENTS, self.points,
                           self.point_jacobians, dynamics.tau)
        self.impulses = self.solution[dynamics.n:]
        """The constraint impulses L (a view of ``solution``, after q'+)."""
        self.solve_data = (dt, self.rows, self.target, self.factor, self.reduced,
                           self.schur, self.solution, self.out)

    def step(self, time: float) -> str | None:
        """``FastStepper.step`` in one compiled call (class docstring)."""
        road = self.rolling.road
        if not isinstance(road, FlatRoad):
            return super().step(time)
        dynamics = self.dynamics
        skel = dynamics.skeleton
        reads = self.reads
        reads.fresh()
        info = jointed_velocity_step(
            reads.poses, reads.jacobians, *self.mass_data, road.elevation, *self.row_data,
            self.transmission.gear_ratio(), dynamics.positions(), *self.rider_data,
            skel.getCoriolisAndGravityForces(), dynamics.velocities(), *self.solve_data)
        self.drift = float(self.out[0])
        self.finish_step(info, self.impulses)
        return None


class RollingStepper(FastStepper):
    """``FastStepper`` for the rolling plant on a flat road without a jointed rider (the
    benchmark bicycle; road59 with its rider fused, whose crank adds the transmission row):
    both wheels' rows, the transmission row and the solve with DART's M and h in one compiled
    call (``rolling_kernel.rolling_velocity_step``: the blocks' functions on the same arrays,
    the same bits as ``FastStepper``). Built by ``build_stepper``; on another road it steps
    block by block."""

    def __init__(self, dynamics: PlantDynamics, dt: float, rolling: RollingContacts,
                 transmission: Transmission | None) -> None:
        super().__init__(dynamics, dt)
        expected = [rolling] + ([transmission] if transmission is not None else [])
        if ([constraint for constraint, _, _ in self.blocks] != expected
                or dynamics.reads is not None or dynamics.springs):
            raise ModelError("the compiled rolling step needs exactly the rolling (and "
                             "transmission) rows, DART's mass matrix and no springs",
                             field="stepper", value=[type(c).__name__ for c, _, _ in
                                                     self.blocks])
        self.rolling = rolling
        self.transmission = transmission
        (_, rear, rear_radius, rear_dofs), (_, front, front_radius, front_dofs) = rolling.nodes
        self.rear, self.front = rear, front
        self.rear_dofs, self.front_dofs = rear_dofs, front_dofs
        self.radii = np.array([rear_radius, front_radius])
        self.drive = (np.array([transmission.hub_dof, transmission.crank_dof], dtype=np.int64)
                      if transmission is not None else np.array([-1, -1], dtype=np.int64))
        self.world = dart.dynamics.Frame.World()
        self.out = np.zeros(1)
        self.impulses = self.solution[dynamics.n:]
        """The constraint impulses L (a view of ``solution``, after q'+)."""
        self.solve_data = (dt, self.rows, self.target, self.factor, self.reduced,
                           self.schur, self.solution, self.out)

    def _height(self, node: dart.dynamics.BodyNode) -> float:
        """A wheel centre's height, read as ``RollingContacts.velocity_rows`` reads it."""
        if self.rolling.centred:
            return float(node.getCOM()[2])
        return float(node.getTransform().translation()[2])

    def step(self, time: float) -> str | None:
        """``FastStepper.step`` in one compiled call (class docstring)."""
        road = self.rolling.road
        if not isinstance(road, FlatRoad):
            return super().step(time)
        dynamics = self.dynamics
        skel = dynamics.skeleton
        rear, front, world = self.rear, self.front, self.world
        gear = self.transmission.gear_ratio() if self.transmission is not None else 0.0
        info = rolling_velocity_step(
            rear.getJacobian(world), self.rear_dofs, self._height(rear),
            front.getJacobian(world), self.front_dofs, self._height(front), self.radii,
            road.elevation, BAUMGARTE_RATE, self.drive, gear, skel.getMassMatrix(),
            dynamics.tau, skel.getCoriolisAndGravityForces(), dynamics.velocities(),
            *self.solve_data)
        self.drift = float(self.out[0])
        self.finish_step(info, self.impulses)
        return None


class AccurateStepper:
    """Advance one ``dt`` with DOP853 (rtol 1e-10, atol 1e-12).

    The integrator persists across steps while the generalised forces stay the same (no load,
    or constant torques), so it keeps its own, usually much longer, steps and the state at
    each step's end comes from its dense output (of the same order); a change of forces or
    gear, a reset, or a rotation vector past 3 pi / 2 restarts it there."""

    name = "accurate"

    def __init__(self, dynamics: PlantDynamics, dt: float) -> None:
        self.dynamics = dynamics
        self.dt = dt
        self.drift = 0.0
        self.solver: DOP853 | None = None
        self.solver_tau = np.zeros(dynamics.n)
        self.dense: Any = None
        self.dense_key: tuple[int, float] = (0, math.nan)
        self.forces_tau: NDArray[np.float64] | None = None
        """The last step's generalised forces, for its contact forces (solved on demand)."""

    def reset(self) -> None:
        """Drop the integrator and the pending contact-force solve."""
        self.solver = None
        self.forces_tau = None

    def restart(self) -> None:
        """Restart the integrator at the next step (the equations changed)."""
        self.solver = None

    def step(self, time: float) -> str | None:
        """Advance the skeleton from ``time`` by ``dt`` with the pending ``dynamics.tau``."""
        dynamics = self.dynamics
        skel = dynamics.skeleton
        n = dynamics.n
        target = time + self.dt
        solver = self.solver
        if solver is None or not np.array_equal(dynamics.tau, self.solver_tau):
            state = np.concatenate([skel.getPositions(), skel.getVelocities()])
            solver = DOP853(dynamics.derivative, time, state, t_bound=math.inf,
                            rtol=1e-10, atol=1e-12)
            self.solver, self.solver_tau = solver, dynamics.tau.copy()
        while solver.t < target:
            solver.step()
            if solver.status == "failed":
                self.solver = None
                return f"the accurate integrator failed at t = {time:.4f} s"
        if solver.t == target:
            final = solver.y
        else:
            # DOP853's interpolant costs three more evaluations: build it once per solver step.
            if self.dense_key != (id(solver), solver.t):
                self.dense, self.dense_key = solver.dense_output(), (id(solver), solver.t)
            final = self.dense(target)
        q, qd = final[:n].copy(), final[n:]
        angle = math.sqrt(float(q[0:3] @ q[0:3]))
        if angle > 1.5 * math.pi:
            q[0:3] *= (angle - 2.0 * math.pi) / angle
            self.solver = None
        skel.setPositions(q)
        skel.setVelocities(qd)
        self.forces_tau = dynamics.tau.copy()
        return None

    def update_contact_forces(self) -> None:
        """Solve the last step's contact forces at the present state (once)."""
        if self.forces_tau is not None and self.dynamics.contact_rows:
            self.dynamics.accelerations(self.forces_tau)
        self.forces_tau = None


STEPPER_CLASSES = {"fast": FastStepper, "accurate": AccurateStepper}
"""Stepper class by ``PlantOptions.stepper`` name."""


def build_stepper(name: str, dynamics: PlantDynamics, dt: float, rolling: RollingContacts,
                  rider: RiderConstraints | None, transmission: Transmission | None
                  ) -> FastStepper | AccurateStepper:
    """The stepper named ``name`` (``STEPPER_CLASSES``) for ``dynamics``; the fast one as a
    ``JointedStepper`` (one compiled call a step) where the constraints are ``rolling`` on a
    flat road, the ``rider``'s loops and the ``transmission``, with the reads' mass matrix
    and no springs, and as a ``RollingStepper`` where they are ``rolling`` on a flat road
    (and the ``transmission``) with DART's mass matrix and no springs."""
    if (name == "fast" and rider is not None and transmission is not None
            and isinstance(rolling.road, FlatRoad) and dynamics.reads is not None
            and not dynamics.springs and len(dynamics.constraints) == 3
            and rolling in dynamics.constraints and transmission in dynamics.constraints):
        return JointedStepper(dynamics, dt, rolling, rider, transmission)
    if (name == "fast" and rider is None and isinstance(rolling.road, FlatRoad)
            and rolling.compiled is None and dynamics.reads is None and not dynamics.springs
            and rolling in dynamics.constraints
            and len(dynamics.constraints) == 1 + (transmission in dynamics.constraints)):
        return RollingStepper(dynamics, dt, rolling,
                              transmission if transmission in dynamics.constraints else None)
    return STEPPER_CLASSES[name](dynamics, dt)
