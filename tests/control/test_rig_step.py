"""The road rig's compiled step (``control.rig_step.FusedRigStep``, one ``rig_kernel``
call a step) rides the same ride as the loads applied one by one: the kernel is their
arithmetic operation for operation, so the plant's state, the recorded rows and the energy
account (the power balance of paper §5, tyres §6, drag §5.3) are the same to the bit, on
the 30 m bends and on a straight road, in calm air and in a crosswind. Only the loads'
own distances differ, by rounding: numba's ``math.hypot`` is the C library's, CPython's its
own (both within 1 ulp a step)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest

from workbench.components.drag import Wind
from workbench.course.builders import bends_course
from workbench.core.paths import COURSES_DIR
from workbench.course.course import Course
from workbench.course.course_files import read_course
from workbench.experiments.road_rides import COURSE_DT, road_scenario
from workbench.plant.road_surface import CourseRoad
from workbench.scenario.simulation import Simulation

STEPS = 400
"""2 s of 5 ms steps: from 10 m before the first bend well into it at 9 m/s."""


def _road(name: str):
    if name == "bends":
        return bends_course(straight=10.0)
    if name == "loop":  # 100 m into the validation table's loop: its first bend ahead
        return read_course(COURSES_DIR / "loop_with_bends.gpx").segment(1400.0, 1700.0)
    return Course.from_profile(np.arange(0.0, 301.0, 5.0), np.zeros(61), name="straight",
                               synthetic=True)


def _rides(road: str, wind: Wind) -> tuple[Simulation, Simulation]:
    # On the loop the rider brakes for the bends from the start (a 0.02 g limit).
    scenario = road_scenario("benchmark", power=200.0, course=_road(road), dt=COURSE_DT,
                             speed=9.0, wind=wind, duration=STEPS * COURSE_DT,
                             cornering_limit_g=0.02 if road == "loop" else None)
    fused, loads = Simulation(scenario), Simulation(scenario, fused_step=False)
    for sim in (fused, loads):
        sim.rig.follower.precompute(speed_range=(7.0, 11.0), max_lateral_acceleration=0.3)
    return fused, loads


def _state(sim: Simulation) -> list[float]:
    skeleton = sim.plant.skeleton
    return skeleton.getPositions().tolist() + skeleton.getVelocities().tolist()


def _ride_side_by_side(fused: Simulation, loads: Simulation, *, single_steps: int):
    """Ride both to the end (``single_steps`` steps of one, then the run loop's), asserting
    every step's state equal to the bit, both finished, their rows and energy account
    equal; the two results."""
    fused.sample()
    loads.sample()
    for _ in range(single_steps):
        fused.step(1)
        loads.step(1)
        assert _state(fused) == _state(loads)
    while fused.running:
        fused.advance()
        loads.advance()
        assert _state(fused) == _state(loads)
    assert loads.status == fused.status == "finished"
    ours, theirs = fused.result(), loads.result()
    pd.testing.assert_frame_equal(ours.frame, theirs.frame, check_exact=True)
    assert dataclasses.asdict(ours.energy) == dataclasses.asdict(theirs.energy)
    return ours, theirs


@pytest.mark.parametrize("road, wind", [
    ("bends", Wind.constant()), ("bends", Wind.constant(4.0, 200.0)),
    ("straight", Wind.constant()), ("straight", Wind.constant(4.0, 200.0)),
    ("loop", Wind.constant(3.0, 90.0))], ids=["bends-calm", "bends-crosswind",
                                              "straight-calm", "straight-crosswind",
                                              "loop-braking-wind"])
def test_fused_step_rides_the_per_load_ride(road: str, wind: Wind) -> None:
    """Every step's state equal to the bit (steps of one and the run loop's), the run's
    rows and energy account equal, the loads' readouts the same: on the 30 m bends, on a
    straight road, and on the loop of the validation table (its road's height under the
    wheels) braking for its first bend."""
    fused, loads = _rides(road, wind)
    assert fused.fused is not None and fused.fused.applies() and loads.fused is None
    ours, theirs = _ride_side_by_side(fused, loads, single_steps=40)
    a, b = fused.rig, loads.rig
    assert a.tyres.forces == b.tyres.forces and a.tyres.power == b.tyres.power
    assert a.tyres.states == b.tyres.states
    assert a.aero.force.tolist() == b.aero.force.tolist() and a.aero.power == b.aero.power
    assert a.power.last_power == b.power.last_power and a.power.work == b.power.work
    assert a.follower.integral == b.follower.integral and a.follower.last == b.follower.last
    assert a.balance.last_torque == b.balance.last_torque
    assert a.gears.gear == b.gears.gear
    assert a.gears.shifter.events == b.gears.shifter.events  # the kernel's shifts
    assert a.aero.distance == pytest.approx(b.aero.distance, rel=1e-13)
    assert a.power.distance == pytest.approx(b.power.distance, rel=1e-13)
    # The comparison saw the follower lean into the bends, the brakes at work and a shift.
    if road == "bends":
        assert abs(ours.frame["roll"]).max() > 0.2
    if road == "loop":
        assert isinstance(fused.plant.road, CourseRoad)
        assert a.extra[0].braking_force == b.extra[0].braking_force > 0.0
        assert a.extra[0].speed_limit == b.extra[0].speed_limit
        assert a.gears.shifter.events  # braking, it shifted down (in the kernel)
        assert fused.plant.road.last_segment == loads.plant.road.last_segment


def test_another_load_steps_load_by_load() -> None:
    """A load the kernel does not know (here a second meter) hands the rig back to the
    per-load path, which rides on from the same state; removing it hands it back again."""
    fused, loads = _rides("bends", Wind.constant())
    fused.step(50)
    loads.step(50)

    class Counter:
        phase = "meters"
        calls = 0

        def apply(self, plant) -> None:
            Counter.calls += 1

    extra = Counter()
    fused.plant.add_load(extra)
    assert not fused.fused.applies()
    fused.step(30)
    loads.step(30)
    assert Counter.calls == 30 and _state(fused) == _state(loads)
    fused.plant.remove_load(extra)
    assert fused.fused.applies()
    fused.step(30)
    loads.step(30)
    assert _state(fused) == _state(loads)


def test_fused_step_ends_a_fall_as_the_loads_do() -> None:
    """Released leaning 0.6 rad with no time to catch it, the bicycle falls: the same step,
    status and reason as the per-load run (the plant's own status check rules)."""
    scenario = road_scenario("benchmark", power=200.0, course=_road("straight"),
                             dt=COURSE_DT, speed=3.0, duration=3.0)
    scenario = dataclasses.replace(scenario, initial=dataclasses.replace(
        scenario.initial, roll=0.6))
    fused, loads = Simulation(scenario), Simulation(scenario, fused_step=False)
    assert fused.fused is not None
    while fused.running:
        fused.advance()
        loads.advance()
    assert fused.status == loads.status == "fallen"
    assert fused.reason == loads.reason
    assert fused.plant.time == loads.plant.time and _state(fused) == _state(loads)


def test_fused_step_rides_the_crank_transmission_as_the_loads_do() -> None:
    """The browser's time trial (``library.time_trial``) on road59, whose crank drives the
    rear hub through the transmission's constraint row (the fast stepper's KKT solve, the
    crank torque P / omega on the crank): the fused step is now picked and rides the same
    400 steps as the loads to the bit (the follower's nodes designed as each ride meets
    them), the rows and energy account equal."""
    from workbench.model.files import load_model
    from workbench.scenario.library import time_trial

    model = load_model("road59")
    scenario = time_trial(model, _road("bends"), speed=9.0, power=200.0, cda=0.32,
                          wind=Wind.constant(3.0, 60.0))
    scenario = dataclasses.replace(scenario, duration=STEPS * COURSE_DT, finish_m=None,
                                   sample_interval=0.05)
    fused, loads = Simulation(scenario), Simulation(scenario, fused_step=False)
    assert fused.plant.transmission is not None and fused.plant.integrator.m == 1
    assert fused.fused is not None and fused.fused.applies() and loads.fused is None
    ours, theirs = _ride_side_by_side(fused, loads, single_steps=20)
    assert fused.rig.power.last_power == loads.rig.power.last_power
    assert abs(ours.frame["roll"]).max() > 0.2


def _readouts(sim: Simulation) -> list:
    plant = sim.plant
    contacts = [(c.point, c.forward, c.contact_velocity, c.penetration)
                for c in plant.wheel_contact_values()]
    return [plant.position.tolist(), plant.yaw, plant.roll, plant.pitch, plant.speed,
            plant.roll_rate, plant.kinetic_energy(), plant.potential_energy(), contacts,
            plant.point_velocity("rear_frame", plant.position)]


def test_the_kernels_last_read_seeds_the_plants_reads_to_the_bit() -> None:
    """After a fused ``step`` the plant's reads of the state come from the kernel's final
    read (``FusedRigStep.reads``): every readout a sample takes from them (contact point,
    attitude, speed, energies, both wheels' contacts, a body point's velocity) equals a
    fresh read of the same state (``set_state`` of the plant's own snapshot empties the
    cache)."""
    fused, _ = _rides("bends", Wind.constant(4.0, 200.0))
    for _ in range(5):
        fused.step(20)
        seeded = _readouts(fused)
        fused.plant.set_state(fused.plant.state())
        assert _readouts(fused) == seeded
