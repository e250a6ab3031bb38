"""The plant's per-state caches and compiled hot path (issue 12 part 2) give what the direct
computation gives, and go stale at no change of state.

The readouts cached per state (the contact point ``position``, ``speed``, body poses and the
body-node Jacobians behind ``apply_body_force``) must equal a freshly built plant's after
``set_state``, ``set_configuration`` and ``step``; the compiled KKT solve must solve the
system (Golub and Van Loan, Matrix Computations, algorithm 3.4.1: partial pivoting); the
jointed rider's compiled velocity rows must be ``RiderConstraints.rows`` (paper §4.1-4.3).
"""

from __future__ import annotations

import dartpy as dart
import numpy as np
import pytest

from workbench.plant import build_plant
from workbench.plant.constraints import BAUMGARTE_RATE
from workbench.plant.kkt import lu_solve_in_place, solve_velocity_step


def fresh_plant_at(state, **options):
    """A newly built plant put in ``state`` (nothing cached from earlier states)."""
    plant = build_plant("benchmark", **options)
    plant.set_state(state)
    return plant


@pytest.mark.parametrize("contact", ["rolling", "tyre"])
def test_position_and_speed_follow_set_state_and_step(contact: str) -> None:
    """After each change of state the cached readouts equal a fresh plant's, exactly (the
    same DART state, the same arithmetic), and they do change with the state."""
    plant = build_plant("benchmark", contact=contact)
    plant.reset(speed=5.0, roll=0.1, steer=0.05, roll_rate=0.2)
    first_position, first_speed = plant.position, plant.speed
    plant.step(50)
    assert plant.status == "running"
    fresh = fresh_plant_at(plant.state(), contact=contact)
    np.testing.assert_array_equal(plant.position, fresh.position)
    assert plant.speed == fresh.speed
    assert np.linalg.norm(plant.position - first_position) > 0.1  # 50 ms at 5 m/s
    assert plant.speed != first_speed
    later = plant.state()
    plant.set_state(yaw=1.0, roll=-0.05, speed=3.0, position=(2.0, -1.0))
    fresh = build_plant("benchmark", contact=contact)
    fresh.set_state(yaw=1.0, roll=-0.05, speed=3.0, position=(2.0, -1.0))
    np.testing.assert_array_equal(plant.position, fresh.position)
    assert plant.speed == fresh.speed
    assert plant.speed == pytest.approx(3.0, rel=1e-12)
    plant.set_state(later)
    np.testing.assert_array_equal(plant.position, fresh_plant_at(later, contact=contact).position)


def test_set_configuration_invalidates() -> None:
    """``set_configuration`` (raw positions and velocities) moves the cached readouts."""
    plant = build_plant("benchmark")
    plant.reset(speed=4.0)
    before = plant.position
    positions = plant.skeleton.getPositions()
    positions[3] += 0.5  # the rear hub half a metre forward
    velocities = 2.0 * plant.skeleton.getVelocities()
    plant.set_configuration(positions, velocities)
    assert plant.position[0] == pytest.approx(before[0] + 0.5, abs=1e-12)
    assert plant.speed == pytest.approx(8.0, rel=1e-12)


def test_position_is_a_copy() -> None:
    """Changing the returned contact point does not change the cached one."""
    plant = build_plant("benchmark")
    plant.reset(speed=4.0)
    point = plant.position
    point[:] = 99.0
    assert plant.position[0] != 99.0


def test_body_force_uses_this_steps_jacobian() -> None:
    """``apply_body_force`` after a step gives J^T f with DART's Jacobian of the body point at
    the new state (to rounding, 1e-12 of |J^T f|), not the cached one of the step before."""
    plant = build_plant("benchmark", contact="tyre")
    plant.reset(speed=5.0, roll=0.2, steer=0.1)
    force = np.array([10.0, -30.0, 400.0])
    plant.apply_body_force("front_wheel", force, plant.body_centre("front_wheel"))
    plant.clear_forces()
    plant.step(20)
    node = plant.wheel_nodes["front"]
    point = plant.body_centre("front_wheel") + np.array([0.01, 0.2, -0.3])
    plant.apply_body_force("front_wheel", force, point)
    pose = node.getTransform().matrix()
    offset = pose[:3, :3].T @ (point - pose[:3, 3])
    direct = force @ plant.skeleton.getLinearJacobian(node, offset,
                                                       dart.dynamics.Frame.World())
    applied = plant.generalized_forces()
    assert np.max(np.abs(applied - direct)) < 1e-12 * np.max(np.abs(direct))


def test_compiled_solve_matches_numpy() -> None:
    """The compiled elimination solves random well-conditioned systems as numpy.linalg.solve
    does (to 1e-12 relative) and reports an exactly singular one like dgesv's info."""
    rng = np.random.default_rng(12)
    for size in (17, 46):
        matrix = rng.normal(size=(size, size)) + size * np.eye(size)
        rhs = rng.normal(size=size)
        work, solution = matrix.copy(), rhs.copy()
        assert lu_solve_in_place(work, solution) == 0
        expected = np.linalg.solve(matrix, rhs)
        assert np.max(np.abs(solution - expected)) < 1e-12 * np.max(np.abs(expected))
    singular = np.ones((3, 3))
    assert lu_solve_in_place(singular, np.ones(3)) == 2


def test_velocity_step_solves_the_kkt_system() -> None:
    """``solve_velocity_step`` returns (q'+, L) with M q'+ - A^T L = M q' + dt (tau - h) and
    A q'+ = v_target (residuals under 1e-12 of the right-hand side), and reports dependent
    constraint rows (a singular Schur complement)."""
    rng = np.random.default_rng(3)
    n, m, dt = 10, 7, 1e-3
    root = rng.normal(size=(n, n))
    mass = root @ root.T + n * np.eye(n)
    rows = rng.normal(size=(m, n))
    target, force, bias, qd = (rng.normal(size=k) for k in (m, n, n, n))
    solution = np.zeros(n + m)
    buffers = np.zeros((n, n)), np.zeros((n, m)), np.zeros((m, m))
    assert solve_velocity_step(mass, rows, target, force, bias, qd, dt, *buffers,
                               solution) == 0
    velocity, impulse = solution[:n], solution[n:]
    top = mass @ qd + dt * (force - bias)
    assert np.max(np.abs(mass @ velocity - rows.T @ impulse - top)) < 1e-12 * np.max(np.abs(top))
    assert np.max(np.abs(rows @ velocity - target)) < 1e-12 * np.max(np.abs(target))
    dependent = np.vstack([rows, rows[:1]])  # a repeated row: S singular
    buffers = np.zeros((n, n)), np.zeros((n, m + 1)), np.zeros((m + 1, m + 1))
    assert solve_velocity_step(mass, dependent, np.zeros(m + 1), force, bias, qd, dt,
                               *buffers, np.zeros(n + m + 1)) != 0


@pytest.mark.parametrize("hold_lean", [False, True])
def test_rider_velocity_rows_are_the_rows(hold_lean: bool) -> None:
    """The jointed rider's compiled velocity rows equal ``RiderConstraints.rows`` (A, and
    the targets -a g) to 1e-14, at a state away from the reference pose (rolled, steered,
    after 0.15 s of pedalling motion)."""
    options = dict(rider_joints=True, lean_joint=True, hold_lean=True) if hold_lean else dict(
        rider_joints=True)
    plant = build_plant("road59", **options)
    plant.reset(speed=5.0, roll=0.05, steer=0.05, roll_rate=0.3)
    plant.step(150)
    assert plant.status == "running"
    rider = plant.rider
    rows, errors, _ = rider.rows(plant.skeleton.getVelocities(), with_bias=False,
                                 rate=BAUMGARTE_RATE)
    fast_rows = np.full(rows.shape, np.nan)
    target = np.full(rider.n_rows, np.nan)
    worst = rider.velocity_rows(fast_rows, target, BAUMGARTE_RATE)
    assert np.max(np.abs(fast_rows - rows)) < 1e-14
    assert np.max(np.abs(target + BAUMGARTE_RATE * errors)) < 1e-14
    assert worst == pytest.approx(float(np.max(np.abs(errors))), rel=1e-12)
    assert worst > 0.0


def test_mass_matrix_from_the_body_reads_is_darts() -> None:
    """The jointed rider's fast step uses M = sum m J_c^T J_c + J_w^T I J_w from its body
    reads (Featherstone §6.2): DART's mass matrix to 1e-12 of its largest entry, at a state
    the reads were refreshed for after ``set_state`` (not the one before)."""
    plant = build_plant("road59", rider_joints=True)
    plant.reset(speed=5.0, roll=0.1, steer=0.1, roll_rate=0.3)
    plant.step(50)
    reads = plant.body_reads
    assert plant.dynamics.reads is reads and reads.exact_mass
    moved = plant.state()
    plant.reset(speed=3.0)
    reads.fresh()
    plant.set_state(moved)
    reads.fresh()
    expected = plant.skeleton.getMassMatrix()
    assert np.max(np.abs(reads.mass_matrix() - expected)) < 1e-12 * np.max(np.abs(expected))


@pytest.mark.parametrize("contact", ["rolling", "tyre"])
def test_cached_rates_and_contacts_are_darts(contact: str) -> None:
    """The joint rates, angles and the wheel contacts read from the per-state cache equal
    DART's direct reads and ``WheelContact``'s arrays exactly, after a step and after
    ``set_configuration`` (the cache follows the state)."""
    plant = build_plant("benchmark", contact=contact)
    plant.reset(speed=5.0, roll=0.1, steer=0.05, roll_rate=0.2)
    skeleton = plant.skeleton
    for change in ("step", "configuration"):
        if change == "step":
            plant.step(20)
        else:
            positions = skeleton.getPositions()
            positions[plant.dof["steer"]] += 0.02
            plant.set_configuration(positions, 1.1 * skeleton.getVelocities())
        for joint, index in plant.dof.items():
            assert plant.joint_rate(joint) == skeleton.getVelocity(index)
            assert plant.joint_angle(joint) == skeleton.getPosition(index)
        assert plant.rear_wheel_rate == skeleton.getVelocity(plant.dof["rear_hub"])
        assert plant.steer_rate == skeleton.getVelocity(plant.dof["steer"])
        assert plant.steer == skeleton.getPosition(plant.dof["steer"])
        np.testing.assert_array_equal(plant.position, plant.ground_point())
        for values, record in zip(plant.wheel_contact_values(), plant.wheel_contacts()):
            for name in ("point", "normal", "forward", "lateral", "contact_velocity",
                         "angular_velocity"):
                np.testing.assert_array_equal(getattr(record, name), getattr(values, name))
            assert (record.spin_rate, record.camber, record.penetration) == (
                values.spin_rate, values.camber, values.penetration)
