"""``apply_body_wrench`` (issue 12): a force at a point plus a torque on a body, summed per
body node and applied in one compiled call before the step, gives the generalised forces of
the principle of virtual work, tau = J_p^T f + J_w^T m (Featherstone, Rigid Body Dynamics
Algorithms, §2.9), with DART's own Jacobians of the point and the body as the reference; and
the tyre load's aligning moment as a torque gives the generalised forces of the force pair
it replaced (a couple c at arm a is the torque a x c), to rounding.
"""

from __future__ import annotations

import dartpy as dart
import numpy as np
import pytest

from workbench.loads.tyres import TyreContactLoad
from workbench.plant import build_plant

WORLD = dart.dynamics.Frame.World()


def leaned_tyre_plant():
    """The benchmark bicycle on tyres, leaned, steered and rolling (every Jacobian column
    nonzero)."""
    plant = build_plant("benchmark", contact="tyre")
    plant.reset(speed=5.0, roll=0.2, steer=0.1, roll_rate=0.3)
    plant.step(10)
    return plant


def direct_wrench(plant, body, force, point, torque):
    """J_p^T f + J_w^T m from DART's Jacobians of the point and of the body's node."""
    node = plant.built.nodes[plant.built.body_node[body]].node
    pose = node.getTransform().matrix()
    offset = pose[:3, :3].T @ (np.asarray(point) - pose[:3, 3])
    linear = plant.skeleton.getLinearJacobian(node, offset, WORLD)
    angular = plant.skeleton.getAngularJacobian(node, WORLD)
    return np.asarray(force) @ linear + np.asarray(torque) @ angular


def test_wrenches_on_several_bodies_are_the_virtual_work_of_each() -> None:
    """Two wrenches on the front wheel and one on the rear frame, applied together, equal
    the sum of DART's J_p^T f + J_w^T m of each to 1e-12 of the largest entry."""
    plant = leaned_tyre_plant()
    centre = plant.body_centre("front_wheel")
    pushes = [("front_wheel", [10.0, -30.0, 400.0], centre + [0.01, 0.2, -0.3], [1.0, 2.0, -3.0]),
              ("front_wheel", [-5.0, 7.0, 20.0], centre + [0.3, -0.1, 0.0], [0.0, -4.0, 0.5]),
              ("rear_frame", [-40.0, 3.0, 0.0], plant.centre_of_mass(), [0.2, 0.0, 6.0])]
    expected = np.zeros(plant.n)
    for body, force, point, torque in pushes:
        plant.apply_body_wrench(body, force, point, torque)
        expected += direct_wrench(plant, body, force, point, torque)
    applied = plant.generalized_forces()
    assert np.max(np.abs(applied - expected)) < 1e-12 * np.max(np.abs(expected))
    plant.clear_forces()
    assert not np.any(plant.generalized_forces())


def test_pending_wrench_on_a_wheel_counts_in_its_spin_torque() -> None:
    """A forward force F at the rear wheel's top (r above the centre, in the wheel plane)
    drives the wheel by F r about its axle before the step has applied it."""
    plant = build_plant("benchmark", contact="tyre")
    plant.reset(speed=5.0)
    radius = plant.wheel_radius["rear"]
    top = plant.body_centre("rear_wheel") + [0.0, 0.0, radius]
    plant.apply_body_force("rear_wheel", [25.0, 0.0, 0.0], top)
    assert plant.wheel_spin_torque("rear") == pytest.approx(25.0 * radius, rel=1e-12)


def test_tyre_aligning_moment_as_torque_is_the_force_pair() -> None:
    """The tyre load's generalised forces (force at the offset point plus M_z n as a torque)
    equal those of its former application, F - c at the point and c at the point plus
    0.1 m forward with c = (M_z / 0.1) lateral, to 1e-12 of the largest entry."""
    plant = leaned_tyre_plant()
    load = TyreContactLoad(plant.model)
    load.apply_for(plant, 0.0)
    applied = plant.generalized_forces()
    plant.clear_forces()
    arm = 0.1
    for contact in plant.wheel_contacts():
        forces = load.forces[contact.wheel]
        assert forces.vertical_force > 0.0 and abs(forces.aligning_moment) > 1e-3
        f, lat, n = contact.forward, contact.lateral, contact.normal
        force = (forces.longitudinal_force * f + forces.lateral_force * lat
                 + forces.vertical_force * n)
        point = contact.point + forces.application_forward * f + (
            forces.application_lateral * lat)
        couple = forces.aligning_moment / arm * lat
        plant.apply_body_force(contact.body, force - couple, point)
        plant.apply_body_force(contact.body, couple, point + arm * f)
    pair = plant.generalized_forces()
    assert np.max(np.abs(applied - pair)) < 1e-12 * np.max(np.abs(pair))
