"""``workbench.serve(scenario)`` (issue 11 part 6): the page's "Your scenario" runs the user's
own ``Scenario`` through the one run loop, as ``workbench.run(scenario)`` does; and the one
slider-number check the simulation's and the pacing sliders share.

Without a browser: a real ``Workbench`` (presenter mode, its loop not started, stepped here),
and per-tab mode with a ``TabClient`` (``tab_client.py``) for the menu and a slider's edit."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from tab_client import TabClient
from waiting import free_port, wait_for

from workbench.cli import main as cli
from workbench.core.errors import ModelError
from workbench.core.paths import SCENARIOS_DIR
from workbench.gui.app import Workbench, WorkbenchOptions
from workbench.gui.events import Reset, SetValue
from workbench.gui.pacing_ride import PacingSettings
from workbench.gui.road_view import RoadView, ribbon, road_centre_line
from workbench.gui.scenario_menu import SCENARIOS, USER_SCENARIO
from workbench.gui.serve import serve
from workbench.gui.settings import Settings
from workbench.plant import build_plant
from workbench.scenario.parts import AccurateStepping
from workbench.scenario.scenario import Scenario
from workbench.scenario.simulation import run

SINE_PUSH = SCENARIOS_DIR / "benchmark_sine_road.toml"
"""The benchmark at 5 m/s over a 5 mm, 2 m sine road, pushed 10 N for 0.1 s at 0.5 s."""

GUSTS = SCENARIOS_DIR / "road59_gusts_on_tyres.toml"
"""road59 on tyres riding a power trace into a wind profile (a rider on the crank power)."""


def presenter(scenario: Scenario) -> Workbench:
    """A presenter-mode workbench showing ``scenario``, not started (the test steps it)."""
    options = WorkbenchOptions(port=free_port(), course=None, shared=True, paused=True,
                               scenario=USER_SCENARIO)
    return Workbench(options, scenario=scenario)


# -- the one slider-number check ------------------------------------------------------------

@pytest.mark.parametrize("settings, field, value, message", [
    (Settings(), "launch_speed", 13.0, "must be between 0.5 and 12 m/s"),
    (Settings(), "trail", -0.5, "must be between -0.1 and 0.2 m"),
    (PacingSettings(), "cp", 50.0, "must be between 100 and 500 W"),
    (PacingSettings(), "wprime_kj", 41.0, "must be between 0 and 40 kJ"),
])
def test_both_slider_kinds_refuse_a_value_out_of_range_alike(settings, field, value, message):
    """``Settings.with_value`` and ``PacingSettings.with_value`` share
    ``slider_limits.checked_number``: one line naming the field and the value, the range
    written the same way (``{low:g}``) for both."""
    with pytest.raises(ModelError) as caught:
        settings.with_value(field, value)
    text = str(caught.value)
    assert message in text and field in text and f"{value:g}" in text and "\n" not in text
    for bad in ("fast", math.nan, math.inf):
        with pytest.raises(ModelError, match=field):
            settings.with_value(field, bad)


def test_a_value_inside_the_range_is_taken_as_a_float():
    assert Settings().with_value("power", "350").power == 350.0
    assert PacingSettings().with_value("cp", 300).cp == 300.0


# -- "Your scenario" is the scenario's own run ----------------------------------------------

def test_your_scenario_is_the_scenarios_own_run_road_and_push():
    """The shipped sine-road scenario (paper §3.3 road, §7.2 push) served: over its first
    1.5 s the page's snapshots are ``workbench.run(scenario)``'s rows (roll to 1e-9 rad, the
    rear contact's height to 1e-9 m), the road height drawn under the rear contact is the
    sine z = 5 mm sin(2 pi x / 2 m) and is where the run's contact is (to 0.05 mm, as
    test_plant_simulate checks the file), and the push acts from 0.5 s for 0.1 s with its
    10 N, as the file says."""
    scenario = Scenario.from_toml(SINE_PUSH).with_duration(1.5)
    reference = run(scenario).frame.set_index("t")
    bench = presenter(scenario)
    try:
        simulation = bench.simulation
        assert simulation.settings.scenario == USER_SCENARIO
        assert simulation.scenarios == (USER_SCENARIO, *SCENARIOS)
        pushing_times = []
        for k in range(1, 151):
            simulation.step(10)  # one sample interval (0.01 s of 1 ms steps)
            snap = simulation.snapshot()
            row = reference.iloc[k]
            assert snap.time == pytest.approx(reference.index[k], abs=1e-9)
            assert snap.roll == pytest.approx(row["roll"], abs=1e-9)
            assert snap.position[2] == pytest.approx(row["z"], abs=1e-9)
            x, y = snap.position[:2]
            assert snap.road_height == pytest.approx(
                0.005 * math.sin(2 * math.pi * x / 2.0), abs=1e-12)
            assert snap.road_height == pytest.approx(row["z"], abs=5e-5)
            if snap.pushing:
                pushing_times.append(snap.time)
                assert snap.push_force == pytest.approx(10.0)
        assert pushing_times[0] == pytest.approx(0.50, abs=1e-6)
        assert pushing_times[-1] == pytest.approx(0.59, abs=1e-6)
        assert len(pushing_times) == 10
        assert np.ptp(reference["z"]) == pytest.approx(0.01, abs=2e-4)  # it rode the sine
        assert simulation.status == "finished"  # the scenario's own 1.5 s
        simulation.apply(Reset())  # Reset re-runs it: the same first second again
        simulation.step(500)
        assert simulation.time == pytest.approx(0.5)
        assert simulation.snapshot().roll == pytest.approx(reference["roll"].iloc[50],
                                                           abs=1e-9)
    finally:
        bench.stop()


def test_a_slider_that_does_not_apply_is_refused_and_a_geometry_slider_reruns_it():
    """The sine-road scenario has no rider: the power slider is refused naming the field;
    the trail slider re-runs the scenario from its start on the new bicycle."""
    bench = presenter(Scenario.from_toml(SINE_PUSH).with_duration(1.0))
    try:
        simulation = bench.simulation
        assert "power" not in simulation.live_fields
        assert {"trail", "head_angle_deg", "launch_speed"} <= set(simulation.live_fields)
        with pytest.raises(ModelError, match="does not apply to your scenario") as caught:
            simulation.apply(SetValue("power", 300.0))
        assert caught.value.field == "power"
        simulation.step(200)
        simulation.apply(SetValue("trail", 0.1))
        simulation.step(1)
        assert simulation.model.benchmark.c == pytest.approx(0.1)
        assert simulation.time == pytest.approx(0.001)  # from the start again
    finally:
        bench.stop()


def test_a_tab_gets_your_scenario_and_its_power_slider_edits_it():
    """Per-tab mode: a tab's menu lists "Your scenario" before the library's four and starts
    on it; the shipped power-trace scenario rides its trace (150 W at the start) until the
    Power slider is moved, then the slider's constant 300 W."""
    scenario = Scenario.from_toml(GUSTS)
    bench = Workbench(WorkbenchOptions(port=free_port(), course=None, scenario=USER_SCENARIO),
                      scenario=scenario).start()
    tab = TabClient(bench.url)
    try:
        session = wait_for(lambda: next(iter(bench.sessions.sessions.values()), None), 60.0)
        simulation = session.simulation
        assert simulation.settings.scenario == USER_SCENARIO
        wait_for(lambda: tab.saw(USER_SCENARIO) and tab.saw("Self-stability"), 30.0)
        assert {"power", "wind_speed", "cda"} <= set(simulation.live_fields)
        wait_for(lambda: simulation.time > 0.05, 60.0)
        assert simulation.rider.power.power is scenario.rider.power  # the trace itself
        session.events.post(SetValue("power", 300.0))
        wait_for(lambda: simulation.rider.power.power == 300.0, 30.0)
        assert simulation.edited == {"power"}
    finally:
        tab.close()
        bench.stop()


def test_a_scenario_the_page_cannot_run_is_one_modelerror_naming_the_field():
    """The accurate stepper has no live view: serve() refuses it before any server starts."""
    scenario = replace(Scenario.from_toml(SINE_PUSH), stepper=AccurateStepping())
    port = free_port()
    with pytest.raises(ModelError) as caught:
        serve(scenario, port=port, block=False)
    assert caught.value.field == "stepper" and "\n" not in str(caught.value)
    with pytest.raises(ModelError, match="no duration|duration"):
        serve(replace(scenario, stepper=Scenario().stepper, duration=0.0), port=port,
              block=False)


def test_serve_still_shows_your_own_plant():
    """``workbench.serve(plant)`` (what example 06 showed before it served a scenario): the
    first run is the user's plant object itself, in presenter mode."""
    plant = build_plant("benchmark", dt=0.001)
    bench = serve(plant, port=free_port(), block=False)
    try:
        assert bench.simulation.plant is plant
        assert bench.simulation.scenarios == SCENARIOS  # no "Your scenario" for a plant
    finally:
        bench.stop()


def test_launch_scenario_file_flag_serves_it_and_refuses_a_bad_one(capsys, tmp_path):
    """``workbench serve --scenario-file`` (and so ``launch.py``, which takes the same flags)
    serves the file on "Your scenario"; a missing file or an accurate-stepper scenario is one
    line, exit status 2, before any server starts."""
    port = str(free_port())
    assert cli.main(["serve", "--scenario-file", str(SINE_PUSH), "--port", port,
                     "--seconds", "0"]) == 0
    assert "Cycling dynamics workbench: open http://127.0.0.1:" in capsys.readouterr().out
    accurate = tmp_path / "accurate.toml"
    accurate.write_text(SINE_PUSH.read_text().replace('stepper = "fast"',
                                                      'stepper = "accurate"'))
    for path, words in ((tmp_path / "none.toml", "none.toml"), (accurate, "stepper")):
        assert cli.main(["serve", "--scenario-file", str(path), "--port", port]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and words in err and "Traceback" not in err


def test_the_user_scenarios_road_is_drawn_while_it_is_selected():
    """The sine road is drawn as a ribbon at the road's height (2 mm below it) along the
    start heading, over the distance the run covers and more; choosing a library scenario
    removes it."""
    bench = presenter(Scenario.from_toml(SINE_PUSH).with_duration(1.0))
    try:
        simulation = bench.simulation
        view = RoadView(bench.server.scene)
        view.frame(simulation)
        assert view.node is not None
        line, heading = road_centre_line(simulation.road, None, start=(0.0, 0.0),
                                         heading=0.0, length=16.0)
        assert line[-1, 0] >= 16.0 and np.all(heading == 0.0)
        assert line[:, 2] == pytest.approx(0.005 * np.sin(np.pi * line[:, 0]) - 0.002,
                                           abs=1e-12)
        mesh = ribbon(line, heading)
        assert mesh.vertices[0::2, 1] == pytest.approx(1.5) and len(mesh.faces) == \
            2 * (len(line) - 1)
        simulation.apply(SetValue("scenario", SCENARIOS[0]))
        simulation.flush()
        view.frame(simulation)
        assert view.node is None and view.drawn is None
    finally:
        bench.stop()
