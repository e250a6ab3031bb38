"""Issue 13 parts 3 and 4 on the simulation facade (the linear stand-in plant): an edit made
after a fall, while paused or when the new plant refuses the current pose is the bicycle the
next Reset launches; the steer stop declares a fall; the fall is stamped in the run's own
clock; the forward speed is the ground speed along the heading."""

from __future__ import annotations

import math

import pytest
from gui_stand_in import LinearStandInPlant

from workbench import load_model
from workbench.core.errors import ModelError
from workbench.gui.events import Push, Reset, SetValue
from workbench.gui.run_end import STEER_STOP
from workbench.gui.simulation import Simulation


class PoseCheckingPlant(LinearStandInPlant):
    """The stand-in with the real plant's check of the initial pose: a reset beyond 60 deg of
    roll is refused ("initial roll must be within +-60 deg", ``workbench.plant``)."""

    def reset(self, *, speed, roll=0.0, **state):
        if abs(roll) > math.radians(60.0):
            raise ModelError("initial roll must be within +-60 deg", field="roll", value=roll)
        super().reset(speed=speed, roll=roll, **state)


def fallen_simulation() -> Simulation:
    """The benchmark bicycle launched at 1 m/s, far below its 4.29 m/s weave speed (Meijaard
    2007 Table 2), with a push: it capsizes within a few seconds."""
    simulation = Simulation(load_model("benchmark"), plant_factory=PoseCheckingPlant)
    simulation.apply(SetValue("launch_speed", 1.0))
    simulation.apply(Push(force=50.0))
    for _ in range(200):
        simulation.step(50)
        if not simulation.running:
            break
    assert simulation.status == "fallen"
    return simulation


def test_a_trail_change_after_a_fall_is_the_bicycle_reset_launches():
    """The lesson's step (issue 13): fall, change the trail, Reset. The change used to raise
    'initial roll must be within +-60 deg' and be lost; now the fallen bicycle stays where it
    lies, no error, and Reset launches the new trail upright."""
    simulation = fallen_simulation()
    fallen_at = simulation.stop_time
    simulation.apply(SetValue("trail", 0.03))
    simulation.flush()  # no ModelError
    assert simulation.status == "fallen" and simulation.stop_time == fallen_at
    assert simulation.model.benchmark.c == pytest.approx(0.03)
    simulation.apply(Reset())
    simulation.step(10)
    assert simulation.running
    assert simulation.plant.model.benchmark.c == pytest.approx(0.03)
    assert abs(simulation.plant.roll) < 0.05


def test_a_rebuild_the_new_plant_refuses_is_kept_for_the_next_reset():
    """Running at 70 deg of roll (a pose the checking plant refuses to start from): a trail
    change cannot carry the state over; it is said (ModelError naming the next Reset) and
    the next Reset launches the new trail."""
    simulation = Simulation(load_model("benchmark"), plant_factory=PoseCheckingPlant)
    original = simulation.plant
    original.q[0] = math.radians(70.0)  # set, not stepped: the plant still reports running
    simulation.apply(SetValue("head_angle_deg", 73.0))
    with pytest.raises(ModelError, match="next Reset"):
        simulation.flush()
    assert simulation.plant is original
    assert 90.0 - math.degrees(simulation.model.benchmark.lam) == pytest.approx(73.0)
    simulation.apply(Reset())
    simulation.step(1)
    assert 90.0 - math.degrees(simulation.plant.model.benchmark.lam) == pytest.approx(73.0)


def test_the_fall_is_stamped_in_the_runs_own_clock():
    """After a geometry rebuild the plant's own clock restarts; the fall time is the run's
    (continuous) time, within one 2 ms chunk of the step that fell, and the reason carries
    no second clock."""
    simulation = Simulation(load_model("benchmark"), plant_factory=PoseCheckingPlant)
    simulation.apply(SetValue("launch_speed", 1.0))
    simulation.step(300)
    simulation.apply(SetValue("trail", 0.07))  # rebuild: plant time back to 0
    simulation.step(1)
    assert simulation.plant.time < simulation.time
    simulation.apply(Push(force=50.0))
    while simulation.running and simulation.time < 20.0:
        simulation.step(2)
    assert simulation.status == "fallen"
    assert simulation.stop_time == pytest.approx(simulation.time, abs=0.002)
    snapshot = simulation.snapshot()
    assert snapshot.stop_time == simulation.stop_time
    assert "t =" not in snapshot.reason


def test_the_steer_stop_declares_a_fall():
    """Steer past 60 deg (a head tube's stop) is a fall, before the steer runs away (issue 13
    saw -231 deg)."""
    simulation = Simulation(load_model("benchmark"), plant_factory=PoseCheckingPlant)
    simulation.step(1)
    simulation.plant.q[1] = -(STEER_STOP + 0.01)  # benchmark steer sign is the opposite
    simulation.step(1)
    assert simulation.status == "fallen" and not simulation.running
    assert "steer" in simulation.snapshot().reason
    simulation.apply(Reset())
    simulation.step(1)
    assert simulation.running


def test_forward_speed_is_the_ground_speed_along_the_heading():
    """The stand-in rolls at its constant 5 m/s along its heading: the readout is 5 m/s
    (to 0.1 %) after a step, whatever the heading."""
    simulation = Simulation(load_model("benchmark"), plant_factory=PoseCheckingPlant)
    simulation.plant.yaw = 2.0
    simulation.step(20)
    assert simulation.snapshot().speed == pytest.approx(5.0, rel=1e-3)
