"""The time trial's pacing choice in the workbench (issue 16 part 4), without a browser: the
optimal plan of ``workbench pace`` drives the rider's crank power by distance on the DART tyre
plant, and the W' readout is Skiba's balance (``workbench.reduced.wprime.wprime_balance``) of
the power actually ridden.
"""

from __future__ import annotations

import numpy as np
import pytest

from workbench import load_model
from workbench.course.course import Course
from workbench.experiments.pacing_study import pace
from workbench.gui.events import SetValue
from workbench.gui.pacing_ride import (
    CONSTANT_POWER,
    OPTIMAL_PLAN,
    PacedSimulation,
    PacingSettings,
    SetPacing,
)
from workbench.gui.simulation import TIME_TRIAL, Settings
from workbench.reduced.martin_pointmass import RiderBike, SteadyWind
from workbench.reduced.wprime import CriticalPower, wprime_balance

PLAN_TIMEOUT_S = 120.0


def hill() -> Course:
    """600 m: 200 m flat, a 4 % climb of 200 m, 200 m of 4 % descent."""
    return Course.from_profile(np.array([0.0, 200.0, 400.0, 600.0]),
                               np.array([0.0, 0.0, 8.0, 0.0]), name="hill")


def paced(pacing: PacingSettings, **settings) -> PacedSimulation:
    return PacedSimulation(load_model("road59"), course=hill(), dt=0.005, pacing=pacing,
                           settings=Settings(scenario=TIME_TRIAL, launch_speed=7.0,
                                             **settings))


def wait_for_plan(simulation: PacedSimulation) -> None:
    simulation.planner.join(PLAN_TIMEOUT_S)
    simulation.step(1)  # the simulation thread takes the finished plan before its next step
    assert simulation.plan is not None, simulation.plan_note


@pytest.mark.slow  # 10 s: rides 3 s on the DART tyre plant
def test_the_plans_power_reaches_the_rider_by_distance_across_a_rebuild():
    """With "Optimal plan" the crank power is the library's plan (``pace`` on the same
    course, rider and physiology: its ``power_w`` against ``distance_m``) at the distance
    ridden, to 1 W (the crank power is P/omega times omega, exact above the 3 rad/s floor),
    not the Power slider's 200 W; it stays on the plan after a trail change mid-ride rebuilds
    the plant (a new power input that counts its distance from zero)."""
    simulation = paced(PacingSettings(pacing=OPTIMAL_PLAN, cp=250.0, wprime_kj=2.0),
                       power=200.0)
    wait_for_plan(simulation)
    mass = float(simulation.model.benchmark.total_mass)
    library = pace(hill(), RiderBike(mass=mass, cda=0.37, crr=0.004, rho=1.22),
                   CriticalPower(250.0, 2000.0), wind=SteadyWind(0.0, 0.0), start_speed=7.0)
    plan = simulation.plan.plan
    assert plan.power == pytest.approx(library.plan.power, abs=1e-3)
    assert np.ptp(plan.power) > 50.0  # a plan, not a constant: harder on the climb

    def check(seconds: float) -> None:
        end = simulation.time + seconds
        while simulation.time < end:
            simulation.step(1)
            # the power input applied this step's power at the distance before the step
            expected = np.interp(simulation.rider.power.distance +
                                 simulation.rider.power.power.offset,
                                 plan.distance, plan.power)
            assert simulation.rider.power.last_power == pytest.approx(expected, abs=1.0)
        assert abs(simulation.rider.power.last_power - 200.0) > 5.0

    check(2.0)
    before = simulation.distance
    simulation.apply(SetValue("trail", 0.07))
    simulation.step(1)
    assert simulation.rider.power.distance < 1.0 < before  # the rebuilt plant's own count
    assert simulation.rider.power.power.offset == pytest.approx(before, abs=0.5)
    check(1.0)
    assert simulation.running


def test_constant_power_rides_the_slider_and_switching_back_restores_it():
    simulation = paced(PacingSettings(pacing=OPTIMAL_PLAN, cp=250.0, wprime_kj=10.0),
                       power=300.0)
    wait_for_plan(simulation)
    simulation.apply(SetPacing("pacing", CONSTANT_POWER))
    for _ in range(100):
        simulation.step(1)
    assert simulation.rider.power.last_power == pytest.approx(300.0, abs=1.0)
    assert simulation.snapshot().readouts["Pacing"] == "constant power"


@pytest.mark.slow  # 10 s: rides 2 s twice on the DART tyre plant
def test_wprime_readout_is_the_librarys_balance_of_the_ridden_power():
    """350 W at CP 250 W with W' = 10 kJ: the page's balance, metered over the loop's step
    chunks (10 steps here, mean power = crank work / duration), equals ``wprime_balance`` on
    the power of every single step to 5 J (its falls 100 W x 2 s = 200 J here: the chunking
    error is second order), and the readout shows it in kJ."""
    simulation = paced(PacingSettings(pacing=CONSTANT_POWER, cp=250.0, wprime_kj=10.0),
                       power=350.0)
    times, powers = [simulation.time], []
    while simulation.time < 2.0:
        before = simulation.rider.power.work
        simulation.step(1)
        powers.append((simulation.rider.power.work - before) / simulation.dt)
        times.append(simulation.time)
    # the same ride metered in chunks of 10 steps
    chunked = paced(PacingSettings(pacing=CONSTANT_POWER, cp=250.0, wprime_kj=10.0),
                    power=350.0)
    while chunked.time < 2.0:
        chunked.step(10)
    t = np.repeat(times, 2)[1:-1]  # each step at its own constant power
    p = np.repeat(powers, 2)
    reference = wprime_balance(t, p, CriticalPower(250.0, 10000.0))[-1]
    assert simulation.meter.balance == pytest.approx(reference, abs=1e-6)
    assert chunked.meter.balance == pytest.approx(reference, abs=5.0)
    assert 10000.0 - reference > 150.0
    text = chunked.snapshot().readouts["W' balance"]
    assert text == f"{chunked.meter.balance / 1000:.1f} of 10 kJ (CP 250 W)"


def test_the_plans_finish_is_shown_beside_the_ridden_one_and_a_bad_value_is_refused():
    simulation = paced(PacingSettings(pacing=CONSTANT_POWER, cp=250.0, wprime_kj=10.0))
    simulation.apply(SetPacing("pacing", OPTIMAL_PLAN))
    assert "planning..." in simulation.snapshot().readouts["Pacing"]
    wait_for_plan(simulation)
    readouts = simulation.snapshot().readouts
    assert readouts["Pacing"] == "optimal plan"
    assert "Plan's predicted finish" in readouts and "Predicted finish (point mass)" in readouts
    with pytest.raises(Exception, match="wprime_kj"):
        simulation.apply(SetPacing("wprime_kj", 99.0))
    assert simulation.pacing.wprime_kj == 10.0
