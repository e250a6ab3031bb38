"""The linear model's push response (``workbench.reduced.push_response``) against two limits
that follow from the equations of motion M q'' + v C1 q' + (g K0 + v^2 K2) q = f of Meijaard
et al. (2007): a very short push leaves the bicycle upright with rates M^-1 f T (the impulse
theorem), and a long push at a self-stable speed settles at the static deflection
q = (g K0 + v^2 K2)^-1 f. Benchmark parameters (Meijaard 2007, Table 1); self-stable between
4.29 and 6.02 m/s (Table 2)."""

from __future__ import annotations

import numpy as np
import pytest

from workbench import load_model
from workbench.core.errors import ModelError
from workbench.reduced.push_response import centre_of_mass, push_forces, push_response
from workbench.reduced.whipple import linear_matrices

P = load_model("benchmark").benchmark


def test_a_short_push_gives_the_rates_of_the_impulse_theorem():
    """F = 50 N for 0.1 ms at 5 m/s: at its end the roll and steer rates are M^-1 f T within
    0.5 % (damping and stiffness change them by order T^2), and the roll is still ~0."""
    duration = 1e-4
    forces = push_forces(P, 50.0, centre_of_mass(P))
    expected_rates = np.linalg.solve(linear_matrices(P).M, forces) * duration
    response = push_response(P, 5.0, 50.0, duration, [duration])
    rates = np.array([response.roll_rate[0], response.steer_rate[0]])
    assert rates == pytest.approx(expected_rates, rel=5e-3)
    assert abs(response.roll[0]) < 1e-6


def test_a_long_push_at_a_self_stable_speed_settles_at_the_static_deflection():
    """A 50 N push held 80 s at 5.5 m/s (inside 4.29-6.02 m/s; the slowest mode there decays
    at 0.117 1/s): the roll and steer reach (g K0 + v^2 K2)^-1 f within 0.5 %; a leftward push at the centre of mass leans the
    bicycle to the left (negative roll in the benchmark's signs)."""
    m = linear_matrices(P)
    v = 5.5
    static = np.linalg.solve(m.g * m.K0 + v**2 * m.K2, push_forces(P, 50.0, centre_of_mass(P)))
    response = push_response(P, v, 50.0, 80.0, [80.0])
    assert [response.roll[0], response.steer[0]] == pytest.approx(static, rel=5e-3)
    assert response.roll[0] < 0


def test_the_response_is_linear_in_the_force_and_zero_before_the_push():
    times = np.linspace(-0.1, 2.0, 50)
    small = push_response(P, 5.0, 10.0, 0.1, times)
    large = push_response(P, 5.0, 50.0, 0.1, times)
    assert large.roll == pytest.approx(5.0 * small.roll, rel=1e-9, abs=1e-15)
    assert np.all(small.roll[times <= 0] == 0.0)


@pytest.mark.parametrize("field,kwargs", [("duration", {"duration": 0.0}),
                                          ("force", {"force": float("nan")})])
def test_bad_push_is_one_clear_error(field, kwargs):
    args = {"force": 50.0, "duration": 0.1} | kwargs
    with pytest.raises(ModelError) as error:
        push_response(P, 5.0, args["force"], args["duration"], [0.5])
    assert error.value.field == field
