"""The compiled tyre model (``components.tyre_kernel``) is the Python tyre model
(``components.tyre.tyre_forces``, paper §6.2 eqs. 4-5) on a grid of slip, camber and load
states: every ``TyreForces`` field and both advanced lag states to 1e-12 (relative to the
field's size, or absolute below 1 N or 1 N m), the linear model and the Magic Formula option
(Pacejka 2012 eq. 4.49) alike."""

from __future__ import annotations

import itertools
import math
from dataclasses import astuple

import numpy as np
import pytest

from workbench.components.tyre import TyreParameters, TyreState, tyre_forces
from workbench.components.tyre_kernel import (
    FORCE_FIELDS,
    forces_record,
    parameter_array,
    tyre_forces_into,
)

TOLERANCE = 1e-12

SLIP_VELOCITIES = (-1.5, -0.2, 0.0, 0.05, 0.8)
"""V_y (m/s) at 9 m/s: slip angles from -9 to +5 deg (and past the Magic Formula peak)."""
CAMBERS = (-0.6, -0.05, 0.0, 0.3)
"""Camber (rad): to 34 deg of lean."""
PENETRATIONS = (-0.001, 0.0, 0.0015, 0.004)
"""Tyre deflection (m): off the road, touching, 150 N and 400 N at 100 N/mm."""


def python_and_kernel(p: TyreParameters, inputs: dict, start: tuple[float, float],
                      static_load: float | None):
    """(the Python model's forces and states, the kernel's) from the same lag states."""
    state = TyreState(*start)
    expected = tyre_forces(p, state, static_load=static_load, **inputs)
    out = np.zeros(len(FORCE_FIELDS))
    lagged = tyre_forces_into(
        parameter_array(p), start[0], start[1], inputs["v_forward"], inputs["v_lateral"],
        inputs["slip_velocity_forward"], inputs["camber"], inputs["penetration"],
        inputs["penetration_rate"], inputs["wheel_radius"], inputs["spin_sign"],
        inputs["dt"], 0.5, inputs.get("slip_mass", math.inf), inputs.get("spin_torque", 0.0),
        math.nan if static_load is None else static_load, out)
    return (expected, (state.slip_force, state.slip_aligning_moment)), (
        forces_record(out.tolist()), lagged)


@pytest.mark.parametrize("saturating", [False, True])
@pytest.mark.parametrize("static_load", [None, 392.0])
def test_kernel_is_the_python_tyre_model_on_a_grid(saturating: bool,
                                                   static_load: float | None) -> None:
    p = TyreParameters(saturating=saturating)
    checked = 0
    for v_lateral, camber, penetration in itertools.product(SLIP_VELOCITIES, CAMBERS,
                                                            PENETRATIONS):
        inputs = dict(v_forward=9.0, v_lateral=v_lateral, slip_velocity_forward=0.01,
                      camber=camber, penetration=penetration, penetration_rate=-0.02,
                      wheel_radius=0.34, spin_sign=math.tanh(9.0 / 0.1), dt=0.005,
                      slip_mass=0.9, spin_torque=3.0)
        (expected, states), (ours, lagged) = python_and_kernel(p, inputs, (40.0, -1.5),
                                                               static_load)
        for name, a, b in zip(FORCE_FIELDS, astuple(expected), astuple(ours)):
            assert abs(a - b) <= TOLERANCE * max(1.0, abs(a)), (name, v_lateral, camber,
                                                               penetration)
        for a, b in zip(states, lagged):
            assert abs(a - b) <= TOLERANCE * max(1.0, abs(a))
        checked += 1
    assert checked == len(SLIP_VELOCITIES) * len(CAMBERS) * len(PENETRATIONS)


def test_kernel_holds_the_lags_without_relaxation_and_at_standstill() -> None:
    """No relaxation length (the steady values at once), dt = 0 (the lags held, as a
    linearisation asks) and a wheel at rest (the speed floor) give the Python model's
    numbers too."""
    for p, v_forward, dt in ((TyreParameters(relaxation_length=0.0), 9.0, 0.005),
                             (TyreParameters(), 9.0, 0.0), (TyreParameters(), 0.0, 0.005)):
        inputs = dict(v_forward=v_forward, v_lateral=0.3, slip_velocity_forward=-0.02,
                      camber=0.1, penetration=0.003, penetration_rate=0.0,
                      wheel_radius=0.3, spin_sign=math.tanh(v_forward / 0.1), dt=dt)
        (expected, states), (ours, lagged) = python_and_kernel(p, inputs, (12.0, 0.4), None)
        np.testing.assert_allclose(astuple(ours), astuple(expected), rtol=TOLERANCE,
                                   atol=TOLERANCE)
        np.testing.assert_allclose(lagged, states, rtol=TOLERANCE, atol=TOLERANCE)
