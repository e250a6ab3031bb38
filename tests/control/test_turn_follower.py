"""The tyre plant's steady turns, its linearisation about them and the follower designed on
them (``workbench.linearisation.steady_turn``, ``workbench.control.turn_follower``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import workbench
from workbench.components.tyre import tyres_from_model_sections
from workbench.control.controllers import BalanceController, Track
from workbench.control.turn_follower import TurnFollower
from workbench.core.errors import ModelError
from workbench.course.builders import bends_course
from workbench.linearisation.steady_turn import TurnLinearisation
from workbench.linearisation.tyre_stability import TyrePlantLinearisation, tyre_modes


@pytest.fixture(scope="module")
def model():
    return workbench.load_model("benchmark")


@pytest.fixture(scope="module")
def tyres(model):
    return tyres_from_model_sections(model.sections, source=model.source)


@pytest.fixture(scope="module")
def turns(model, tyres):
    return TurnLinearisation(model, tyres)


def test_straight_running_modes_are_the_tyre_plants(model, tyres):
    """About straight running the reduced, yaw-free linearisation must hold the weave of the
    full tyre-plant linearisation (``tyre_stability``, itself checked against Meijaard 2007
    with stiff tyres): the reduction drops only cyclic coordinates. Without rolling resistance,
    so that the full linearisation's state (no drive torque) is a steady one too: measured
    2e-11 apart."""
    rolling = tuple(t.with_changes(rolling_resistance=0.0) for t in tyres)
    speed = 6.0
    full = tyre_modes(TyrePlantLinearisation(model, rolling), speed).weave
    turns = TurnLinearisation(model, rolling)
    a, _ = turns.linearise(turns.trim(speed, 0.0))
    eigenvalues = np.linalg.eigvals(a[:turns.size, :turns.size])
    assert np.min(np.abs(eigenvalues - full)) < 1e-8 * abs(full)


@pytest.mark.parametrize("speed, lean_deg", [(8.0, 10.0), (15.0, 37.0)])
def test_steady_turn_obeys_newtons_second_law(turns, speed, lean_deg):
    """In the trimmed turn the rear contact runs on the circle asked for (yaw rate = kappa
    |v_contact|, solved to 1e-9) and the tyres' horizontal forces are the centripetal force of
    the whole mass, m r^2 (C - G) with C the circle's centre and G the centre of mass
    (Newton's second law; no drag in the trim), to 0.5 %; the lean is the point-mass lean
    atan(v^2 kappa / g) within 2 deg (tyre width and gyroscopic moments move it a little)."""
    curvature = 9.81 * math.tan(math.radians(lean_deg)) / speed**2
    turn = turns.trim(speed, curvature)
    plant, load = turns.plant, turns.lin.load
    turns.lin._set(turns.full_state(turn.state))
    load.apply_for(plant, 0.0)
    horizontal = np.zeros(2)
    for contact in plant.wheel_contacts():
        forces = load.forces[contact.wheel]
        horizontal += (forces.lateral_force * contact.lateral
                       + forces.longitudinal_force * contact.forward)[:2]
    # The contact travels at -heading_error from the rear frame's heading (0 here); the
    # circle's centre is 1 / kappa to its left.
    travel = -turn.heading_error
    centre_of_turn = plant.position[:2] + np.array([-math.sin(travel),
                                                    math.cos(travel)]) / curvature
    centripetal = plant.total_mass * turn.yaw_rate**2 * (centre_of_turn
                                                         - plant.centre_of_mass()[:2])
    assert np.linalg.norm(horizontal - centripetal) < 5e-3 * np.linalg.norm(centripetal)
    assert math.degrees(-turn.roll) == pytest.approx(lean_deg, abs=2.0)


def test_trimmed_turn_on_a_30_m_circle_at_15_mps_leans_37_9_deg(turns):
    """docs/road_plant.md: the trimmed turn on a 30 m circle at 15 m/s leans 37.9 deg (the
    point-mass lean atan(v^2 / (g R)) is 37.4 deg)."""
    turn = turns.trim(15.0, 1.0 / 30.0)
    assert math.degrees(-turn.roll) == pytest.approx(37.9, abs=0.1)
    assert math.degrees(math.atan(15.0**2 / (9.81 * 30.0))) == pytest.approx(37.4, abs=0.1)


def test_no_steady_turn_is_a_clear_error(turns):
    with pytest.raises(ModelError, match="speed/curvature"):
        turns.trim(float("nan"), 0.0)
    with pytest.raises(ModelError, match="speed/curvature"):
        turns.trim(-3.0, 0.01)


def test_designs_are_stable_across_speed_and_lean(model, tyres):
    """Every node's LQR closes a stable loop on its own linear plant, from 3 to 20 m/s and from
    upright to 45 deg of lean either way (the upright design leaves the tyre plant's 4 Hz
    steer-roll mode unstable beyond about 30 deg at 15 m/s)."""
    follower = TurnFollower(model, tyres, Track(bends_course()), None,
                            BalanceController(model.benchmark))
    for i in (1, 6, 10, 12):
        for j in (0, 2, 5, 8, 10):
            design = follower.design(i, j)
            assert design is not None
            a, b = follower.linearisation.linearise(design.turn)
            closed = np.linalg.eigvals(a - b @ design.gain[None, :])
            assert closed.real.max() < 0.0, (follower.speeds[i], follower.accelerations[j])


def test_bad_weight_is_named(model, tyres):
    with pytest.raises(ModelError, match="lateral_error"):
        TurnFollower(model, tyres, Track(bends_course()), None,
                     BalanceController(model.benchmark), weights={"lateral_error": -1.0})


def test_rotation_matrix_is_the_exponential_map():
    """Rodrigues' formula against scipy's rotation-vector conversion (and near zero)."""
    from scipy.spatial.transform import Rotation

    from workbench.linearisation.steady_turn import rotation_matrix

    for vector in ([0.3, -0.2, 1.1], [1e-12, 0.0, 0.0], [0.0, 3.0, 0.1]):
        expected = Rotation.from_rotvec(vector).as_matrix()
        assert np.abs(rotation_matrix(np.array(vector)) - expected).max() < 1e-12


def test_bracket_cache_gives_the_schedules_weights_and_designs(model, tyres):
    """The per-bracket lookup of ``TurnFollower.apply`` (``blend_at``) gives
    ``scheduled``'s weights to the bit and ``_blend``'s stacked designs, between nodes, on a
    node (a corner of zero weight left out) and a second time from the kept bracket."""
    follower = TurnFollower(model, tyres, Track(bends_course()), None,
                            BalanceController(model.benchmark))
    for speed, curvature in ((9.0, 0.0317), (9.0, -0.0317), (8.0, 0.0), (10.0, 0.02),
                             (9.0, 0.0317), (8.0, 0.0), (8.7, 0.0123)):
        parts = follower.scheduled(speed, curvature)
        stack, constants = follower._blend(parts)
        weights, cached_stack, cached_constants, rolls, _ = follower.blend_at(
            speed, curvature)
        assert weights == [weight for weight, _ in parts]
        assert cached_stack is stack and cached_constants == constants
        assert rolls == [design.turn.roll for _, design in parts]
