"""Issue 11 parts 1-3: a scenario is data (TOML round trip, checked values), one run loop
every command goes through, one column vocabulary, and the paper's step steer defined once."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import workbench.scenario.simulation as loop
from workbench import load_model
from workbench.cli.main import main
from workbench.components.drag import Wind
from workbench.core.errors import ModelError
from workbench.plant.road_surface import SineRoad
from workbench.scenario.columns import COLUMNS, PLANT_COLUMNS
from workbench.scenario.parts import (
    PAPER_STEP_STEER,
    AccurateStepping,
    Controllers,
    Disturbances,
    Environment,
    InitialState,
    ModelChoice,
    Push,
    RiderInputs,
    StraightRoadSpec,
    TyreContact,
    UprightFollowing,
)
from workbench.scenario.scenario import Scenario

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.toml"))
FIXTURES = ROOT / "tests" / "fixtures"


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_shipped_scenarios_round_trip_through_toml(path):
    """Every shipped scenario written back as TOML reads as the same scenario."""
    scenario = Scenario.from_toml(path)
    assert Scenario.from_text(scenario.to_toml(), source=str(path)) == scenario


def test_every_part_round_trips():
    """A scenario using every part (model edits, a straight road, wind, a rider, a follower,
    the step steer, a push at the system centre of mass, tyres, the accurate stepper, a
    finish distance) survives ``to_toml`` / ``from_text`` unchanged."""
    scenario = Scenario(
        model=ModelChoice(name="road59", trail_m=0.07, head_angle_deg=73.0,
                          rider_mass_kg=75.0, total_mass_kg=90.0),
        initial=InitialState(speed=9.0, roll=0.01, steer=-0.002, roll_rate=0.1,
                             steer_rate=0.0, heading=0.3, x=1.0, y=-2.0),
        road=StraightRoadSpec(length_m=500.0),
        environment=Environment(rho=1.2, wind=Wind.constant(3.0, 270.0)),
        rider=RiderInputs(power=250.0, lean=True, cda=0.3, crr=0.005, gears=False,
                          cornering_limit_g=0.5),
        controllers=Controllers(balance=True, follower=UprightFollowing()),
        disturbances=Disturbances(pushes=(Push(20.0, 1.0, 0.2, "rear_frame", "system"),),
                                  step_steer=PAPER_STEP_STEER, steer_torque=0.5),
        contact=TyreContact(), stepper=AccurateStepping(), dt=0.002, duration=30.0,
        finish_m=200.0, sample_interval=0.1, name="everything", description="all parts")
    assert Scenario.from_text(scenario.to_toml()) == scenario
    sine = Scenario(road=SineRoad(0.01, 3.0, 0.5), duration=1.0)
    assert Scenario.from_text(sine.to_toml()) == sine


@pytest.mark.parametrize("table, field, value", [
    ("[rider]\npower_w = -5.0", "rider.power_w", "-5"),
    ('[controllers]\nfollower = "magic"', "controllers.follower", "magic"),
    ("[environment]\nrho = 3.0", "environment.rho", "3"),
    ("[step_steer]\nangle_deg = 45.0", "step_steer.angle_deg", "45"),
    ('[road]\ntype = "grade"\ngradient = 0.5', "road.gradient", "0.5"),
    ('[rider]\nlean = "yes"', "rider.lean", "yes"),
])
def test_bad_values_are_one_line_naming_key_and_value(table, field, value):
    """A value outside its range (``workbench.core.checks.QUANTITIES``) or of the wrong kind
    is one ModelError line naming the key and the value."""
    text = f'model = "benchmark"\nspeed = 5.0\nduration = 1.0\n\n{table}\n'
    with pytest.raises(ModelError) as error:
        Scenario.from_text(text, source="bad.toml")
    message = str(error.value)
    assert field in message and value in message and "\n" not in message


def test_a_step_steer_needs_a_balance_controller():
    with pytest.raises(ModelError, match="balance"):
        loop.run(Scenario(disturbances=Disturbances(step_steer=PAPER_STEP_STEER),
                          duration=0.01))


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_each_shipped_scenario_runs(path):
    """Each shipped scenario runs (its first 0.05 s here; the whole runs are checked against
    their claims in tests/plant/test_plant_nonlinear.py and test_plant_simulate.py): the
    frame starts with ``t``, has the plant's columns, and the bicycle is still up."""
    run = loop.run(Scenario.from_toml(path).with_duration(0.05))
    assert run.status == "finished"
    assert run.frame.columns[0] == "t" and set(PLANT_COLUMNS) <= set(run.frame.columns)
    assert run.frame["t"].iloc[-1] == pytest.approx(0.05)
    assert set(run.frame.columns) <= set(COLUMNS)


class Reached(Exception):
    """Raised by the spy on the run loop: the command got there."""


@pytest.fixture()
def spy(monkeypatch):
    """Replace the run loop's ``Simulation.finish`` by a recorder that stops the command."""
    seen: list[Scenario] = []

    def finish(self):
        seen.append(self.scenario)
        raise Reached(self.scenario.name)

    monkeypatch.setattr(loop.Simulation, "finish", finish)
    return seen


SHORT = 'model = "benchmark"\nspeed = 5.0\nduration = 0.05\n'


@pytest.mark.parametrize("argv, check", [
    (["simulate", "{scenario}", "--quiet"], lambda s: s.duration == 0.05),
    (["ride", "--duration", "1", "--json"],
     lambda s: isinstance(s.contact, TyreContact) and s.rider.power == 200.0),
    (["ride", "--course", "bends", "--json"],
     lambda s: s.finish_m == pytest.approx(s.road.course.distance[-1] - 0.5)),
    (["steer-step", "--json"], lambda s: s.disturbances.step_steer.rise_s == 0.1),
    (["rider", "--ride", "0.1"], lambda s: s.rider.pedalling == "fused"),
    (["rider", "--ride", "0.1", "--jointed"], lambda s: s.rider.pedalling == "jointed"),
    (["timetrial", "flat_straight_10km", "--power", "200", "--mass", "80", "--cda", "0.3",
      "--crr", "0.004", "--model", "dart"],
     lambda s: s.model.total_mass_kg == 80.0 and s.rider.power == 200.0),
    (["pace", str(FIXTURES / "course_distance.csv"), "--cp", "300", "--wprime", "20000",
      "--mass", "80", "--cda", "0.3", "--crr", "0.004", "--model", "dart"],
     lambda s: s.model.total_mass_kg == 80.0),
    (["predict", str(FIXTURES / "ride.tcx"), "--mass", "80", "--cda", "0.3", "--crr", "0.004",
      "--model", "dart"], lambda s: s.model.total_mass_kg == 80.0),
])
def test_each_command_goes_through_the_run_loop(spy, tmp_path, argv, check):
    """simulate, ride (straight and a course), steer-step, rider --ride (fused and jointed),
    timetrial, pace and predict with ``--model dart`` all build a Scenario and run it in the
    one loop (``workbench.scenario.simulation``); validate-rides --dart rides through the same
    ``time_trial(..., model="dart")`` as timetrial."""
    scenario = tmp_path / "short.toml"
    scenario.write_text(SHORT)
    with pytest.raises(Reached):
        main([a.replace("{scenario}", str(scenario)) for a in argv])
    assert len(spy) == 1 and check(spy[0])


def test_gui_scenarios_step_in_the_run_loop(monkeypatch):
    """The browser's scenarios are library scenarios run by the one loop: its plant is the
    loop's, and its steps are the loop's steps."""
    from gui_stand_in import LinearStandInPlant

    from workbench.gui.events import SetValue
    from workbench.gui.simulation import FREE_RIDE, SCENARIOS, Simulation

    steps: list[int] = []
    original = loop.Simulation.step

    def step(self, n=1):
        steps.append(n)
        original(self, n)

    monkeypatch.setattr(loop.Simulation, "step", step)
    simulation = Simulation(load_model("benchmark"), plant_factory=LinearStandInPlant)
    assert isinstance(simulation.session, loop.Simulation)
    assert simulation.plant is simulation.session.plant
    simulation.step(7)
    assert steps == [7] and simulation.time == pytest.approx(0.007)
    assert set(SCENARIOS) >= {FREE_RIDE}
    simulation.apply(SetValue("scenario", FREE_RIDE))
    assert simulation.scenario_for(simulation.model).name == FREE_RIDE


def test_one_column_vocabulary_across_commands():
    """A released run, a road ride and a pedalling ride record their columns under the one
    vocabulary (``docs/run_columns.md``), ``t`` first, and share the plant's columns."""
    from workbench.experiments.pedalling_rides import pedalling_ride
    from workbench.experiments.road_rides import constant_power_run
    from workbench.scenario.simulation import simulate

    frames = [simulate("benchmark", speed=5.0, duration=0.02).frame,
              constant_power_run("benchmark", power=200.0, duration=0.04).frame,
              pedalling_ride(load_model("road59"), 300.0, seconds=0.02).frame]
    for frame in frames:
        assert frame.columns[0] == "t"
        assert set(PLANT_COLUMNS) <= set(frame.columns) <= set(COLUMNS)
        assert list(frame.columns) == [c for c in COLUMNS if c in frame.columns]


def test_step_steer_is_defined_once():
    """The browser's Step steer and ``workbench steer-step`` command the same steer history
    (``PAPER_STEP_STEER``: 4 deg to the right from 1 s in 0.1 s, not held; the paper's
    §6.5): their step-steer loads give the same command at every millisecond."""
    from workbench.experiments.steer_step import steer_step_scenario
    from workbench.gui.events import SetValue
    from workbench.gui.simulation import STEP_STEER, Simulation
    from workbench.scenario.build import build

    model = load_model("road59")
    cli = build(steer_step_scenario(model)).step_steer
    gui = Simulation(model)
    gui.apply(SetValue("scenario", STEP_STEER))
    gui.flush()
    live = gui.session.rig.step_steer
    times = np.arange(0.0, 2.0, 0.001)
    commands = [[load.servo.command(t) for t in times] for load in (cli, live)]
    assert commands[0] == commands[1]
    assert [load.phase_at(1.05) for load in (cli, live)] == ["servo", "servo"]
    assert [load.phase_at(1.1) for load in (cli, live)] == ["released", "released"]
    assert max(np.abs(commands[0])) == pytest.approx(math.radians(4.0), rel=1e-12)


def test_the_docs_examples_are_scenarios():
    """docs/scenarios.md: its first two TOML examples are scenario files (the second one, a
    crosswind ride on tyres with the paper's step steer, runs its first 0.1 s upright); the
    others (the array and tyre keys) are tables that read in a scenario file."""
    text = (ROOT / "docs" / "scenarios.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```toml\n(.*?)```", text, flags=re.S)
    assert len(blocks) == 7
    push, crosswind = (Scenario.from_text(block, source=str(ROOT / "docs" / "x.toml"))
                       for block in blocks[:2])
    for block in blocks[2:]:
        Scenario.from_text('model = "road59"\nspeed = 6.0\nduration = 1.0\n' + block,
                           source=str(FIXTURES / "scenarios" / "x.toml"))
    assert push == Scenario.from_toml(ROOT / "scenarios" / "benchmark_push.toml")
    assert crosswind.disturbances.step_steer == PAPER_STEP_STEER
    run = loop.run(crosswind.with_duration(0.1))
    assert run.status == "finished" and abs(run.frame["roll"].iloc[-1]) < 0.01


def test_the_docs_column_table_is_the_vocabulary():
    """``docs/run_columns.md`` names exactly the run loop's columns (``{wheel}_`` standing for
    ``rear_`` and ``front_``), so the table a user reads is the frame they get."""
    text = (Path(__file__).resolve().parents[2] / "docs" / "run_columns.md").read_text(
        encoding="utf-8")
    named: set[str] = set()
    for line in text.splitlines():
        if line.startswith("| `"):
            for name in re.findall(r"`([^`]+)`", line.split("|")[1]):
                named.update({name.replace("{wheel}", w) for w in ("rear", "front")})
    assert named == set(COLUMNS)
