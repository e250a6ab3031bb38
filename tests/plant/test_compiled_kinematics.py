"""The compiled kinematics of the plant's step (issue 12) are DART's: the body poses and
world Jacobians from the positions (``chain_poses``: DART's exp map and joint transforms,
Lynch and Park, Modern Robotics §3.2.3, §4.1, §5.1) to 1e-12 along rides of the tyre plant
and the jointed rider (``chain_poses.EXACT_POSE``: DART's free-joint Jacobian is R R^T, off
the identity by up to 1e-13 where its exp-map rotation is off orthonormal), and the flat-road contact rows (``contact_kernel``) are the Python
contact equations (Meijaard 2007 §3 knife edge) to the bit."""

from __future__ import annotations

import dartpy as dart
import numpy as np
import pytest

from workbench.plant import build_plant
from workbench.plant.chain_poses import EXACT_POSE
from workbench.plant.contact_kernel import CENTRE, WIDTH

KINEMATICS_TOLERANCE = EXACT_POSE


def darts_poses_and_jacobians(plant):
    skeleton = plant.skeleton
    world = dart.dynamics.Frame.World()
    nodes = [skeleton.getBodyNode(i) for i in range(skeleton.getNumBodyNodes())]
    return ([node.getTransform().matrix() for node in nodes],
            [node.getJacobian(world) for node in nodes])


@pytest.mark.parametrize("options", [dict(model="benchmark", contact="tyre"),
                                     dict(model="road59", rider_joints=True)])
def test_compiled_poses_and_jacobians_are_darts_along_a_ride(options: dict) -> None:
    """Poses and Jacobians equal DART's reads to 1e-12 at every 10th step of a ride from a
    lean and steer (the jointed rider's thighs turn through DART's small-angle branch of the
    exp map below 1e-3 rad, where the series differs from the exact rotation by 1e-10)."""
    options = dict(options)
    plant = build_plant(options.pop("model"), **options)
    assert plant.chain.exact
    plant.reset(speed=5.0, roll=0.1, steer=0.1, roll_rate=0.3)
    for _ in range(8):
        plant.step(10)
        q = plant.skeleton.getPositions()
        poses = plant.chain.poses(q)
        jacobians = plant.chain.jacobians(q, poses)
        dart_poses, dart_jacobians = darts_poses_and_jacobians(plant)
        for k, (pose, jacobian) in enumerate(zip(dart_poses, dart_jacobians)):
            assert np.max(np.abs(poses[k] - pose)) < KINEMATICS_TOLERANCE
            count = plant.chain.counts[k]
            assert np.max(np.abs(jacobians[k, :, :count] - jacobian)) < KINEMATICS_TOLERANCE
    assert plant.status == "running"


def test_centre_of_mass_from_the_compiled_poses_is_darts() -> None:
    """sum m_k (o_k + R_k c_k) / m equals DART's ``getCOM`` to 1e-14 m."""
    plant = build_plant("road59", rider_joints=True)
    plant.reset(speed=5.0, roll=0.2, steer=0.1)
    plant.step(20)
    assert np.max(np.abs(plant.centre_of_mass() - plant.skeleton.getCOM())) < 1e-14


def test_flat_contact_rows_are_the_python_contacts_to_the_bit() -> None:
    """The compiled contact rows hold exactly the values of the Python contact equations
    (``_wheel_contact``) at the same poses and Jacobians."""
    plant = build_plant("benchmark", contact="tyre")
    plant.reset(speed=6.0, roll=0.15, steer=0.1, roll_rate=0.2)
    plant.step(30)
    rows = plant.wheel_contact_array()
    assert rows.shape == (2, WIDTH)
    for row, wheel in zip(rows.tolist(), ("rear", "front")):
        python = plant._wheel_contact(wheel)
        expected = (*python.point, *python.normal, *python.forward, *python.lateral,
                    *python.contact_velocity, python.spin_rate, python.camber,
                    python.penetration, *python.angular_velocity)
        assert row[:CENTRE] == list(expected)
        assert tuple(row[CENTRE:CENTRE + 3]) == tuple(plant._pose(f"{wheel}_wheel")[:3, 3])
