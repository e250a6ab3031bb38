"""The workbench's simulation facade: settings, geometry rebuilds, push, reset, snapshot.

Runs against the linear stand-in plant (``tests/gui_stand_in.py``) so it needs no DART.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from gui_stand_in import LinearStandInPlant

from workbench import load_model
from workbench.core.errors import ModelError
from workbench.gui.events import Push, Reset, SetValue
from workbench.gui.simulation import LAUNCH_ROLL_RATE, Settings, Simulation


@pytest.fixture
def simulation():
    return Simulation(load_model("benchmark"), plant_factory=LinearStandInPlant)


def test_settings_start_from_the_model_geometry(simulation):
    """Benchmark trail c = 0.08 m and head angle 90 - 18 = 72 deg (Meijaard 2007 Table 1)."""
    assert simulation.settings.trail == pytest.approx(0.08)
    assert simulation.settings.head_angle_deg == pytest.approx(72.0)
    assert simulation.plant.roll_rate == pytest.approx(LAUNCH_ROLL_RATE)


@pytest.mark.parametrize("name, value", [("trail", 0.5), ("head_angle_deg", 90.0),
                                         ("wind_speed", float("nan")), ("power", "lots"),
                                         ("scenario", "Moon landing"), ("nope", 1.0)])
def test_out_of_range_values_are_refused_naming_the_field(name, value):
    with pytest.raises(ModelError) as error:
        Settings().with_value(name, value)
    assert name in str(error.value)


def test_a_trail_change_rebuilds_the_plant_keeping_its_state(simulation):
    simulation.step(500)
    before = simulation.plant
    state = (before.speed, before.roll, before.steer, before.roll_rate, before.yaw,
             before.position.copy(), simulation.time)
    changed = []
    simulation.on_model_change = changed.append
    simulation.apply(SetValue("trail", 0.02))
    simulation.apply(SetValue("head_angle_deg", 72.5))
    assert simulation.plant is before  # rebuilt once, before the next step
    simulation.flush()
    after = simulation.plant
    assert after is not before
    assert after.model.benchmark.c == pytest.approx(0.02)
    assert after.model.benchmark.lam == pytest.approx(math.radians(90.0 - 72.5))
    assert changed and changed[-1].benchmark.c == pytest.approx(0.02)
    assert (after.speed, after.roll, after.steer, after.roll_rate, after.yaw) == \
        pytest.approx(state[:5])
    assert after.position == pytest.approx(state[5])
    assert simulation.time == pytest.approx(state[6])


def test_a_refused_geometry_changes_nothing(simulation):
    plant = simulation.plant
    with pytest.raises(ModelError):
        simulation.apply(SetValue("head_angle_deg", 95.0))
    assert simulation.plant is plant and simulation.settings.head_angle_deg == 72.0


def test_push_is_10_newtons_for_a_tenth_of_a_second_and_rolls_the_bicycle(simulation):
    """A 10 N leftward push at the rear frame's centre of mass leans the bicycle left."""
    simulation.apply(SetValue("launch_speed", 5.0))
    simulation.flush()
    simulation.plant.reset(speed=5.0)
    simulation.apply(Push())
    assert simulation.snapshot().pushing
    simulation.step(100)
    assert not simulation.snapshot().pushing
    assert simulation.plant.roll < -1e-4


def test_reset_restarts_time_and_distance(simulation):
    simulation.step(300)
    assert simulation.distance == pytest.approx(5.0 * 0.3, rel=0.02)
    simulation.apply(Reset())
    simulation.flush()
    assert simulation.time == 0.0 and simulation.distance == 0.0


def test_snapshot_holds_every_body_and_a_steer_axis_through_the_trail_point(simulation):
    snap = simulation.snapshot()
    assert snap.body_names == ("rear_frame", "front_frame", "rear_wheel", "front_wheel")
    assert snap.body_rotations.shape == (4, 3, 3)
    bottom, top = snap.steer_axis
    direction = (top - bottom) / np.linalg.norm(top - bottom)
    assert bottom == pytest.approx([1.02 + 0.08, 0.0, 0.0], abs=1e-12)
    assert direction == pytest.approx([-math.sin(math.pi / 10), 0, math.cos(math.pi / 10)])


def test_free_ride_holds_the_rider_up_and_follows_power_and_wind():
    """The free ride on the DART plant (road59, bicycle and rider): the balance controller
    keeps it upright; with 200 W and no wind it settles above its 5 m/s launch speed, and a
    20 m/s head wind (from the east, the heading) slows it, as drag F = 1/2 rho CdA v_a^2
    with v_a the air speed says it must."""
    from workbench.gui.simulation import FREE_RIDE

    simulation = Simulation(load_model("road59"))
    simulation.apply(SetValue("scenario", FREE_RIDE))
    assert set(simulation.live_fields) >= {"power", "wind_speed", "cda"}
    simulation.step(3000)
    calm_speed = simulation.plant.speed
    assert simulation.running and calm_speed > 5.2
    simulation.apply(SetValue("wind_speed", 20.0))
    simulation.apply(SetValue("wind_from_deg", 90.0))
    simulation.step(2000)
    air = simulation.rider.air
    assert simulation.running and simulation.plant.speed < calm_speed - 1.0
    assert float(np.linalg.norm(air.force)) == pytest.approx(
        0.5 * air.rho * 0.37 * air.apparent_speed**2, rel=1e-6)


def test_step_steer_on_the_tyre_plant_gives_slip_and_lateral_force():
    """The paper's manoeuvre (§6.5) live, the step of ``workbench steer-step``: 4 deg right
    at 1 s in 0.1 s. On road59 at 11.1 m/s the front tyre's slip angle and lateral force peak
    at the paper's order of size (2.2 deg and 130 N on its bicycle): near 2.26 deg and 119 N
    (docs/workbench.md), and the rider comes back upright."""
    from workbench.gui.simulation import STEP_STEER

    simulation = Simulation(load_model("road59"))
    for name, value in (("scenario", STEP_STEER), ("power", 400.0), ("launch_speed", 11.1)):
        simulation.apply(SetValue(name, value))
    peak_force = peak_slip = 0.0
    for _ in range(250):
        simulation.step(10)
        snap = simulation.snapshot()
        peak_force = max(peak_force, abs(snap.lateral_force[0]))
        peak_slip = max(peak_slip, abs(math.degrees(snap.slip[0])))
    assert simulation.running and abs(math.degrees(simulation.plant.roll)) < 3.0
    assert 1.0 < peak_slip < 5.0 and 60.0 < peak_force < 300.0
    assert peak_slip == pytest.approx(2.26, abs=0.05)
    assert peak_force == pytest.approx(119.0, abs=5.0)


def test_rider_mass_changes_the_total_mass_and_keeps_the_ride_going():
    """road59's rider is 70 kg: 90 kg adds 20 kg to the plant's total mass, rebuilt in place."""
    simulation = Simulation(load_model("road59"))
    assert "rider_mass" in simulation.live_fields
    before = simulation.plant.total_mass
    simulation.step(200)
    simulation.apply(SetValue("rider_mass", 90.0))
    simulation.flush()
    assert simulation.plant.total_mass == pytest.approx(before + 20.0, abs=1e-9)
    simulation.step(200)
    assert simulation.running and simulation.time == pytest.approx(0.4)
    assert "rider_mass" not in Simulation(load_model("benchmark"),
                                          plant_factory=LinearStandInPlant).live_fields


def test_time_trial_rides_the_course_and_predicts_the_finish():
    """The time trial on the 2.5-mile undulating course (the paper's field-test length,
    4023 m): the course rig rides along it at the set power, and the point-mass prediction
    (Martin 1998) is quicker at 300 W than at 200 W."""
    from pathlib import Path

    from workbench.course.course_files import read_course
    from workbench.gui.simulation import TIME_TRIAL

    course = read_course(Path(__file__).resolve().parents[2] / "courses"
                         / "undulating_2_5_mile.csv")
    simulation = Simulation(load_model("road59"), course=course)
    simulation.apply(SetValue("scenario", TIME_TRIAL))
    simulation.step(400)
    launch = simulation.settings.launch_speed
    assert simulation.running and simulation.distance > 0.7 * launch * simulation.time
    assert simulation.course_length == pytest.approx(4023.36, abs=1.0)
    at_200 = simulation.predicted_finish()
    simulation.apply(SetValue("power", 300.0))
    assert 200.0 < simulation.predicted_finish() < at_200 < 1200.0
    assert "Predicted finish (point mass)" in simulation.snapshot().readouts
    with pytest.raises(ModelError):
        Simulation(load_model("benchmark"), plant_factory=LinearStandInPlant).apply(
            SetValue("scenario", TIME_TRIAL))


def test_a_rebuild_after_a_push_carries_only_what_is_left_of_it():
    """A trail change rebuilds the plant on the run's clock: a push that has ended is
    dropped, one under way keeps only its remaining time (a past push was shifted to a
    negative start and refused, stopping the workbench's loop)."""
    simulation = Simulation(load_model("benchmark"), plant_factory=LinearStandInPlant)
    simulation.apply(Push())
    simulation.step(200)  # past the 0.1 s push
    simulation.apply(Push())
    simulation.step(50)   # half-way through the second
    simulation.apply(SetValue("trail", 0.09))
    simulation.step(1)
    assert len(simulation.pushes) == 1
    push = simulation.pushes[0]
    assert push.start_s == 0.0 and push.duration_s == pytest.approx(0.05, abs=2e-3)
