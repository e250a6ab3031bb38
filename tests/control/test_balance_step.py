"""The upright balance (``BalanceController``, paper §3.5) and the step steer
(``StepSteerLoad``, paper §6.5) in the road rig's compiled step
(``control.balance_kernel``, ``control.rig_step.FusedRigStep``): the browser's Free ride
and Step steer and the flat-road rig of ``benchmarks/road_ride_speed.py`` ride the same
ride as the loads applied one by one, every step's state equal to the bit, the loads'
readouts, the recorded rows and the energy account equal (issue 12: the physics bit for
bit where it can be had; here it can, with numpy's LAPACK and BLAS arithmetic written out).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pandas as pd
import pytest

from workbench.components.drag import Wind
from workbench.control.balance_kernel import balance_arrays, balance_torque
from workbench.control.controllers import BalanceController
from workbench.experiments.road_rides import COURSE_DT, road_scenario
from workbench.loads.timed import LateralPush
from workbench.model.files import load_model
from workbench.plant.euler_kernel import euler_roll_rate
from workbench.plant.rotations import euler_rate_matrix
from workbench.scenario import library
from workbench.scenario.simulation import Simulation


def _state(sim: Simulation) -> list[float]:
    skeleton = sim.plant.skeleton
    return skeleton.getPositions().tolist() + skeleton.getVelocities().tolist()


def _readouts(sim: Simulation) -> tuple:
    rig = sim.rig
    step = rig.step_steer
    return (rig.balance.last_torque, rig.steer_torque, rig.tyres.forces, rig.tyres.states,
            rig.aero.force.tolist(), rig.power.last_power, rig.power.work, rig.gears.gear,
            None if step is None else (step.step_phase, step.servo.torque))


def _gui_ride(name: str, seconds: float, **initial) -> tuple[Simulation, Simulation]:
    """The browser's scenario (``library.free_ride`` / ``step_steer`` on road59, as
    ``gui.scenario_choice.library_scenario`` builds it) fused and load by load."""
    model = load_model("road59")
    ride = library.step_steer if name == "Step steer" else library.free_ride
    scenario = ride(model, speed=5.0, power=150.0, cda=0.32, wind=Wind.constant(3.0, 60.0),
                    duration=seconds)
    if initial:
        scenario = dataclasses.replace(scenario, initial=dataclasses.replace(
            scenario.initial, **initial))
    fused, loads = Simulation(scenario), Simulation(scenario, fused_step=False)
    assert fused.fused is not None and fused.fused.applies() and loads.fused is None
    return fused, loads


def _ride_side_by_side(fused: Simulation, loads: Simulation, *, single_steps: int,
                       seen=None) -> None:
    """Both to the end (``single_steps`` steps of one, then the run loop's), every step's
    state and the loads' readouts equal; then the rows and the energy account."""
    fused.sample()
    loads.sample()
    for _ in range(single_steps):
        fused.step(1)
        loads.step(1)
        assert _state(fused) == _state(loads)
        assert _readouts(fused) == _readouts(loads)
        if seen is not None:
            seen.add((fused.rig.step_steer.step_phase, fused.plant.steer < -math.radians(3.0)))
    while fused.running:
        fused.advance()
        loads.advance()
        assert _state(fused) == _state(loads)
        assert _readouts(fused) == _readouts(loads)
    assert fused.status == loads.status and fused.reason == loads.reason
    ours, theirs = fused.result(), loads.result()
    pd.testing.assert_frame_equal(ours.frame, theirs.frame, check_exact=True)
    assert dataclasses.asdict(ours.energy) == dataclasses.asdict(theirs.energy)


def test_roll_rate_is_numpy_solve() -> None:
    """roll' of E^-1 omega (``euler_kernel.euler_roll_rate``, the plant's ``roll_rate``)
    against ``numpy.linalg.solve``: random headings and leans, rates from 1e-3 to 10 rad/s,
    and the headings where the pivot changes or ties. Equal to the bit on the machine it was
    written on (OpenBLAS's SkylakeX kernels); asserted to 4 units in the last place of the
    rates' scale, since another machine's BLAS may round in another order."""
    rng = np.random.default_rng(3)
    yaws = np.concatenate([rng.uniform(-math.pi, math.pi, 20000),
                           [0.0, math.pi / 4, math.pi / 2, -3 * math.pi / 4, math.pi]])
    for yaw in yaws.tolist():
        roll = float(rng.normal(0.0, 0.4))
        omega = rng.normal(0.0, 1.0, 3) * 10.0 ** rng.uniform(-3.0, 1.0)
        expected = np.linalg.solve(euler_rate_matrix(yaw, roll), omega)[1]
        got = euler_roll_rate(yaw, roll, *omega.tolist())
        scale = float(np.max(np.abs(omega))) / abs(math.cos(roll))
        assert abs(got - expected) <= 4 * np.spacing(scale), (yaw, roll, omega)


def test_balance_torque_is_the_benchmark_torque() -> None:
    """``BalanceController.world_torque`` (the compiled ``balance_torque``: gains by
    np.interp, the 4-element dot as fused multiply-adds, the steady turn of a lean
    reference) against ``benchmark_torque``'s numpy arithmetic mapped to world axes:
    random states at speeds below, on and between the design nodes and beyond the last, to
    1e-12 of the torque's terms (equal to the bit where numpy's dot fuses as OpenBLAS's
    ddot does)."""
    balance = BalanceController(load_model("benchmark").benchmark)
    speeds, gains, constants = balance_arrays(balance)
    rng = np.random.default_rng(4)
    tested = np.concatenate([rng.uniform(0.0, 28.0, 3000), balance.speeds, [0.5, 27.0]])
    for speed in tested.tolist():
        roll, steer, roll_rate, steer_rate = (
            rng.normal(0.0, [0.1, 0.1, 0.5, 1.0]) * 10.0 ** rng.uniform(-3, 0)).tolist()
        balance.roll_reference = float(rng.choice([0.0, rng.normal(0.0, 0.2)]))
        numpy_path = -balance.benchmark_torque(speed, roll, -steer, roll_rate, -steer_rate,
                                               balance.roll_reference)
        compiled = balance.world_torque(speed, roll, steer, roll_rate, steer_rate)
        assert compiled == balance_torque(speed, roll, steer, roll_rate, steer_rate,
                                          balance.roll_reference, speeds, gains, constants)
        terms = float(np.sum(np.abs(balance.gains(max(speed, balance.speeds[0])))
                             * np.abs([roll, steer, roll_rate, steer_rate]))) + 1.0
        assert abs(compiled - numpy_path) <= 1e-12 * terms


@pytest.mark.parametrize("name", ["Free ride", "Step steer"])
def test_gui_rides_are_the_per_load_rides(name: str) -> None:
    """The browser's Free ride (1 s) and Step steer (1.6 s: 4 deg to the right from 1.0 s,
    reached in 0.1 s and released, all three phases) at 1 ms, fused and load by load:
    every step's state, the balance's and the servo's torques, the step's phase, the tyres,
    drag, power and gear equal, the rows and energy account equal."""
    seconds = 1.6 if name == "Step steer" else 1.0
    fused, loads = _gui_ride(name, seconds)
    seen: set[tuple[str, bool]] | None = set() if name == "Step steer" else None
    _ride_side_by_side(fused, loads, single_steps=1200 if seen is not None else 50,
                       seen=seen)
    assert fused.status == "finished"
    if seen is not None:
        # All three phases, and the servo took the steer past 3 deg to the right.
        assert {phase for phase, _ in seen} == {"before", "servo", "released"}
        assert ("servo", True) in seen


def test_a_fall_ends_on_the_same_step() -> None:
    """Launched leaning 0.9 rad and rolling on at 1 rad/s, the balance cannot catch it: the
    fused run falls on the same step with the same reason as the per-load run."""
    fused, loads = _gui_ride("Free ride", 3.0, roll=0.9, roll_rate=1.0)
    _ride_side_by_side(fused, loads, single_steps=0)
    assert fused.status == "fallen" and fused.plant.time == loads.plant.time
    assert fused.plant.time < 2.0


def test_a_push_hands_the_ride_to_the_loads_while_it_lasts() -> None:
    """The browser's push (``LateralPush`` at the system's centre of mass, 0.1 s from now):
    while it acts the rig steps load by load, before and after it the fused step (the ended
    push stays among the plant's loads); the rides stay equal to the bit."""
    fused, loads = _gui_ride("Free ride", 1.0)
    for sim in (fused, loads):
        sim.step(300)
        sim.plant.add_load(LateralPush(40.0, float(sim.plant.time), 0.1, "rear_frame",
                                       at="system"))
    assert not fused.fused.applies(1)
    fused.step(100)
    loads.step(100)
    assert fused.fused.applies(1) and _state(fused) == _state(loads)
    fused.step(200)
    loads.step(200)
    assert _state(fused) == _state(loads) and _readouts(fused) == _readouts(loads)
    assert abs(fused.plant.roll) > 1e-3  # the push moved it


def test_flat_road_rig_is_the_per_load_ride() -> None:
    """The flat-road rig of ``benchmarks/road_ride_speed.py`` (the benchmark bicycle at
    9 m/s, 200 W, upright balance, 5 ms steps, 2 s), fused and load by load."""
    scenario = road_scenario("benchmark", power=200.0, dt=COURSE_DT, speed=9.0,
                             duration=2.0, wind=Wind.constant(4.0, 200.0))
    fused, loads = Simulation(scenario), Simulation(scenario, fused_step=False)
    assert fused.fused is not None and loads.fused is None
    _ride_side_by_side(fused, loads, single_steps=40)
    assert fused.status == "finished"
