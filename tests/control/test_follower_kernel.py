"""The turn follower's compiled control law (``turn_blend.follower_torque``) is the Python it
replaced: the reduced state of ``TurnLinearisation.reduced_state`` (the steady-turn
linearisation's coordinates, paper §5.1) to the bit, on a level road and on a grade."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.components.tyre import tyres_from_model_sections
from workbench.control.turn_blend import index_array, reduced_state_into
from workbench.linearisation.steady_turn import TurnLinearisation
from workbench.plant import build_plant


@pytest.mark.parametrize("grade", [0.0, 0.07])
def test_compiled_reduced_state_is_reduced_states(grade: float) -> None:
    """At a leaned, steered, yawed state of the tyre plant the compiled reduced state and
    yaw equal ``reduced_state``'s exactly."""
    plant = build_plant("benchmark", contact="tyre")
    plant.reset(speed=7.0, roll=0.2, steer=0.08, roll_rate=0.3, heading=0.7)
    plant.step(40)
    linearisation = TurnLinearisation(plant.model,
                                      tyres_from_model_sections(plant.model.sections))
    lags = np.array([30.0, -1.0, 25.0, -0.8])
    q, qd = plant.skeleton.getPositions(), plant.skeleton.getVelocities()
    expected, yaw = linearisation.reduced_state(q, qd, lags, plant.dof, ground_height=0.01,
                                                road_grade=grade)
    out = np.empty(linearisation.size)
    ours = reduced_state_into(q, qd, index_array(plant.dof, linearisation.position_joints),
                              index_array(plant.dof, linearisation.rate_joints), lags, 0.01,
                              grade, out)
    assert ours == yaw
    assert out.tolist() == expected.tolist()
