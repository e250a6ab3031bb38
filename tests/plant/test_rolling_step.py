"""The rolling plant's compiled fast step (``steppers.RollingStepper``: both wheels' rows, the
transmission row and the solve in one call, ``rolling_kernel.rolling_velocity_step``) against
``FastStepper`` block by block: the same functions on the same arrays, so every step equal
to the bit (issue 12, branch jointed-speed; docs/speed.md "The jointed rider's step")."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.plant import build_plant
from workbench.plant.steppers import FastStepper, RollingStepper


class SteerAndDrive:
    """A steer torque and a drive torque that vary with time (so the rows and the solve see
    a changing state, not a steady one)."""

    def apply(self, plant) -> None:
        plant.apply_joint_torque("steer", 0.4 * np.sin(7.0 * plant.time))
        plant.apply_joint_torque("crank", 20.0 + 10.0 * np.cos(11.0 * plant.time))


def _ride(model: str, block_by_block: bool, steps: int = 400):
    plant = build_plant(model, dt=0.001)
    assert isinstance(plant.integrator, RollingStepper)
    if block_by_block:
        plant.integrator = FastStepper(plant.dynamics, plant.dt)
    plant.reset(speed=5.0, roll_rate=0.2)
    plant.add_load(SteerAndDrive())
    records = []
    for _ in range(steps):
        plant.step(1)
        assert plant.status == "running", plant.status_reason
        records.append((plant.skeleton.getPositions(), plant.skeleton.getVelocities(),
                        plant.integrator.rows.copy(), plant.integrator.target.copy(),
                        plant.integrator.drift))
    return plant, records


@pytest.mark.parametrize("model", ["benchmark", "road59"])
def test_compiled_rolling_step_is_the_block_by_block_step_to_the_bit(model: str):
    """0.4 s from 5 m/s with a varying steer and drive torque, the benchmark bicycle (two
    rolling wheels) and road59 with its rider fused (its crank adds the transmission row):
    every step's positions, velocities, rows, targets and drift, and the contact forces at
    the end, are the block-by-block ``FastStepper``'s to the bit."""
    compiled, one = _ride(model, False)
    blocks, other = _ride(model, True)
    for step, (a, b) in enumerate(zip(one, other)):
        for x, y in zip(a, b):
            assert np.array_equal(x, y), f"step {step}"
    forces, reference = compiled.contact_forces(), blocks.contact_forces()
    for wheel in forces:
        assert np.array_equal(forces[wheel], reference[wheel])
