"""The jointed rider's compiled step against the paths it replaced (issue 12, branch
jointed-speed; docs/speed.md "The jointed rider's step").

- ``JointedPedalling`` pushes the pedals in one compiled call (``plant/pedal_kernel.py``)
  where it used ``PedalForces.at``, DART's rear-frame rotation and
  ``RiderConstraints.apply_pedal_force`` (DART's point Jacobian) a leg: the same equations,
  summed in another order, so equal to rounding.
- ``JointedStepper`` fills the rows, M and the solve in one compiled call
  (``plant/jointed_kernel.py``) where ``FastStepper`` goes block by block: the same kernels on
  the same arrays, so every step equal to the bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from workbench.core.errors import ModelError
from workbench.loads.jointed_pedalling import JointedPedalling
from workbench.plant import build_plant
from workbench.plant.kkt import solve_tree_velocity_step, solve_velocity_step
from workbench.plant.steppers import FastStepper, JointedStepper

STEPS = 300
"""0.3 s at 1 ms from 5 m/s: the cranks turn about two thirds of a revolution."""


class PerLegPedalling(JointedPedalling):
    """``JointedPedalling.apply`` as it was before the compiled pedal forces: the table's
    forces from ``PedalForces.at``, turned into world axes by DART's rear-frame rotation and
    applied a leg by ``RiderConstraints.apply_pedal_force``."""

    def apply(self, plant) -> None:
        self.gears.update(plant)
        self.mean_rate = self.gears.mean_rate
        power = float(self.power)
        load = self.forces.at(plant.crank_angle, power, max(self.mean_rate, self._min_rate),
                              self.crank_length)
        rotation = plant.rear_frame_node.getWorldTransform().rotation()
        total = 0.0
        for side, force_xz in (("right", load.right), ("left", load.left)):
            force = rotation @ np.array([force_xz[0], 0.0, force_xz[1]])
            total += plant.rider.apply_pedal_force(side, force)
        self.crank_torque = load.torque
        self.pedal_power = total
        self.work += total * plant.dt


def _plant(block_by_block: bool = False):
    plant = build_plant("road59", dt=0.001, rider_joints=True)
    assert isinstance(plant.integrator, JointedStepper)
    if block_by_block:
        plant.integrator = FastStepper(plant.dynamics, plant.dt)
    plant.reset(speed=5.0, roll_rate=0.1)
    return plant


def _ride(plant, load, steps: int = STEPS):
    """Per step: (q, q', rows, targets, drift, pedal power, crank torque, work)."""
    plant.add_load(load)
    records = []
    for _ in range(steps):
        plant.step(1)
        assert plant.status == "running", plant.status_reason
        integrator = plant.integrator
        records.append((plant.skeleton.getPositions(), plant.skeleton.getVelocities(),
                        integrator.rows.copy(), integrator.target.copy(), integrator.drift,
                        load.pedal_power, load.crank_torque, load.work))
    return records


def test_compiled_step_is_the_block_by_block_step_to_the_bit():
    """Every step's state, constraint rows, targets, drift and pedal power of a 0.3 s
    pedalling ride (200 W) are the block-by-block ``FastStepper``'s to the bit, and so are
    the contact forces at its end."""
    fused, blocks = _plant(), _plant(block_by_block=True)
    one = _ride(fused, JointedPedalling(fused.model, 200.0))
    other = _ride(blocks, JointedPedalling(blocks.model, 200.0))
    for step, (a, b) in enumerate(zip(one, other)):
        for x, y in zip(a, b):
            assert np.array_equal(x, y), f"step {step}"
    forces, reference = fused.contact_forces(), blocks.contact_forces()
    for wheel in forces:
        assert np.array_equal(forces[wheel], reference[wheel])


def test_pedal_kernel_is_the_per_leg_forces_at_every_state_of_a_ride():
    """At every state of a 0.3 s ride the compiled pedal forces' generalised forces equal the
    per-leg path's to 1e-12 of their largest entry (measured 2e-13: the free joint's
    Jacobian, which DART forms as R R^T, differs by that), their power to 1e-12 relative
    (measured 2.2e-13) and the crank torque to 1e-14 relative (measured 7e-16)."""
    plant = _plant()
    load = JointedPedalling(plant.model, 200.0)
    plant.add_load(load)
    worst_tau = worst_power = worst_torque = 0.0
    for _ in range(STEPS):
        plant.step(1)
        assert plant.status == "running", plant.status_reason
        crank, rate = plant.crank_angle, 9.0
        plant.clear_forces()
        old = load.forces.at(crank, 200.0, rate, load.crank_length)
        rotation = plant.rear_frame_node.getWorldTransform().rotation()
        power = sum(plant.rider.apply_pedal_force(
            side, rotation @ np.array([force[0], 0.0, force[1]]))
            for side, force in (("right", old.right), ("left", old.left)))
        tau = plant.generalized_forces()
        plant.clear_forces()
        table_power, scale = load.forces.normalisation(200.0, rate, load.crank_length)
        torque, new_power = plant.rider.apply_pedal_table(
            load.forces.coefficients(table_power), crank, scale, load.crank_length)
        new_tau = plant.generalized_forces()
        plant.clear_forces()
        worst_tau = max(worst_tau, float(np.max(np.abs(new_tau - tau)) / np.max(np.abs(tau))))
        worst_power = max(worst_power, abs(new_power - power) / abs(power))
        worst_torque = max(worst_torque, abs(torque - old.torque) / abs(old.torque))
        readout = plant.rider.pedal_readout
        assert readout[2:].tolist() == pytest.approx(
            [*old.right.tolist(), *old.left.tolist()], rel=1e-13, abs=1e-10)
    assert worst_tau < 1e-12
    assert worst_power < 1e-12
    assert worst_torque < 1e-14


def test_ride_with_the_compiled_pedals_stays_on_the_per_leg_ride():
    """A 0.3 s ride pedalling 200 W with the compiled pedal forces against the same ride with
    the per-leg path (both on the compiled step), at every step: the positions within 1e-13
    (rad or m; measured 8.9e-15), the velocities within 1e-12 (measured 2.2e-13), the rows
    within 1e-13 (measured 2.1e-15), the pedal power within 3e-10 W of about 180 W
    (measured 3.2e-11), the crank torque within 1e-12 N m (measured 8.5e-14) and the work
    within 1e-12 J (measured 8.2e-14)."""
    compiled, per_leg = _plant(), _plant()
    one = _ride(compiled, JointedPedalling(compiled.model, 200.0))
    other = _ride(per_leg, PerLegPedalling(per_leg.model, 200.0))
    worst = np.zeros(6)
    for a, b in zip(one, other):
        worst = np.maximum(worst, [float(np.max(np.abs(a[k] - b[k]))) for k in range(3)]
                           + [abs(a[k] - b[k]) for k in (5, 6, 7)])
    assert worst[0] < 1e-13
    assert worst[1] < 1e-12
    assert worst[2] < 1e-13
    assert worst[3] < 3e-10
    assert worst[4] < 1e-12
    assert worst[5] < 1e-12


def test_compiled_pedal_forces_refuse_a_non_finite_result():
    """A NaN in the table's coefficients is one ModelError naming the pedal forces, and no
    force reaches the plant."""
    plant = _plant()
    load = JointedPedalling(plant.model, 200.0)
    coefficients = load.forces.coefficients(200.0).copy()
    coefficients[3] = math.nan
    with pytest.raises(ModelError, match="pedal forces are not finite"):
        plant.rider.apply_pedal_table(coefficients, 0.3, 1.0, load.crank_length)
    assert not np.any(plant.generalized_forces())


def test_tree_solve_is_the_dense_solve_at_every_state_of_a_ride():
    """At every state of a 0.3 s pedalling ride the tree-factored solve
    (``kkt.solve_tree_velocity_step``, M = L^T L along the kinematic tree) gives the dense
    Cholesky Schur solve's velocities to 3e-14 of their largest entry (measured 3.0e-15) and
    its constraint impulses to 1e-11 of theirs (measured 1.1e-12: the impulses of the nearly
    dependent loop rows are the less well conditioned part)."""
    plant = _plant()
    plant.add_load(JointedPedalling(plant.model, 200.0))
    integrator, reads = plant.integrator, plant.body_reads
    n, m = plant.n, integrator.m
    worst = np.zeros(2)
    for _ in range(STEPS):
        plant.step(1)
        assert plant.status == "running", plant.status_reason
        for constraint, rows, target in integrator.blocks:
            constraint.velocity_rows(plant.velocities(), rows, target)
        reads.fresh()
        mass = reads.mass_matrix()
        force = np.random.default_rng(len(plant.positions())).normal(size=n)
        arguments = (integrator.rows, integrator.target, force,
                     plant.skeleton.getCoriolisAndGravityForces(), plant.velocities(), 1e-3)
        dense, tree = np.zeros(n + m), np.zeros(n + m)
        assert solve_velocity_step(mass, *arguments, np.zeros((n, n)), np.zeros((n, m)),
                                   np.zeros((m, m)), dense) == 0
        assert solve_tree_velocity_step(mass, reads.parents, *arguments, np.zeros((n, n)),
                                        np.zeros((n, m)), np.zeros((m, m)), tree) == 0
        for k, part in enumerate((slice(0, n), slice(n, n + m))):
            worst[k] = max(worst[k], float(np.max(np.abs(tree[part] - dense[part]))
                                           / np.max(np.abs(dense[part]))))
    assert worst[0] < 3e-14
    assert worst[1] < 1e-11


def test_ride_on_the_compiled_step_stays_on_the_dart_mass_matrix_ride():
    """The compiled jointed step (M from the body reads, factored along the tree) against the
    fast step with DART's mass matrix and the dense solve (``dynamics.reads`` None), 0.3 s
    pedalling 200 W: at every step the positions within 3e-13 (m or rad; measured 2.9e-14),
    the velocities within 4e-12 (measured 4.0e-13) and the pedal power within 4e-11 W
    (measured 3.6e-12)."""
    compiled, dart_mass = _plant(), _plant(block_by_block=True)
    dart_mass.dynamics.reads = None
    one = _ride(compiled, JointedPedalling(compiled.model, 200.0))
    other = _ride(dart_mass, JointedPedalling(dart_mass.model, 200.0))
    worst = np.zeros(3)
    for a, b in zip(one, other):
        worst = np.maximum(worst, [float(np.max(np.abs(a[0] - b[0]))),
                                   float(np.max(np.abs(a[1] - b[1]))), abs(a[5] - b[5])])
    assert worst[0] < 3e-13
    assert worst[1] < 4e-12
    assert worst[2] < 4e-11
