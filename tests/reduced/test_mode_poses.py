"""Body poses of the linear bicycle (``workbench.reduced.mode_poses``), which the viewer uses to
animate mode shapes, against the 3D plant's own kinematics (DART, ``workbench.plant``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from workbench import load_model
from workbench.model.bodies import model_bodies
from workbench.reduced.mode_poses import linear_poses, roll_steer_of


def test_roll_and_steer_read_back_from_the_poses():
    """The rotations of ``linear_poses`` carry exactly the roll and steer put in (and a yaw
    and lateral shift move the whole bicycle, not its roll or steer)."""
    model = load_model("benchmark")
    p = model.benchmark
    for roll, steer in ((0.1, -0.2), (-0.05, 0.3), (0.0, 0.0)):
        poses = linear_poses(model_bodies(model), p, roll=roll, steer=steer, yaw=0.2,
                             lateral=0.3)
        read = roll_steer_of(poses["rear_frame"][1], poses["front_frame"][1], p.lam)
        assert read == pytest.approx((roll, steer), abs=1e-12)
        assert poses["rear_wheel"][0][1] == pytest.approx(
            0.3 + math.cos(0.2) * (-math.sin(roll) * p.rR), abs=1e-9)


def test_poses_match_the_plant_within_second_order():
    """At roll 0.1 rad and steer 0.15 rad the DART plant (which closes the front contact by
    pitching the rear frame, a second-order effect) places every body within 2 mm and turns it
    within 2e-3 (rotation-matrix entries) of the linear kinematics (Meijaard 2007 §3: pitch is
    zero to first order in roll and steer)."""
    plant_module = pytest.importorskip("workbench.plant")
    model = load_model("benchmark")
    plant = plant_module.build_plant(model)
    plant.reset(speed=5.0, roll=0.1, steer=0.15)
    exact = plant.body_poses()
    linear = linear_poses(model_bodies(model), model.benchmark, roll=0.1, steer=0.15)
    assert set(exact) == set(linear)
    for name, (position, rotation) in exact.items():
        assert np.asarray(position) == pytest.approx(linear[name][0], abs=2e-3), name
        assert np.abs(np.asarray(rotation) - linear[name][1]).max() < 2e-3, name
    # and the linear poses are not trivially right: with no steer they are off by the steer
    unsteered = linear_poses(model_bodies(model), model.benchmark, roll=0.1, steer=0.0)
    assert np.abs(np.asarray(exact["front_frame"][1]) - unsteered["front_frame"][1]).max() > 0.1
