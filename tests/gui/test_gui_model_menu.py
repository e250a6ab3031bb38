"""Issue 14 part 4 "change ... the model": the page's Model menu (``workbench.gui.model_menu``)
with a pinned design, and the tyre plots of a user's scenario on tyres (decided from the run,
``workbench.gui.plot_views.rides_tyres``, not from the scenario's name).

Without a browser: real ``Workbench`` sessions in presenter mode (the linear stand-in plant
for the menu: fast), and ``workbench.serve(scenario)`` on the shipped tyre scenario."""

from __future__ import annotations

import math

import numpy as np
import pytest
from waiting import free_port
from waiting import wait_for as wait_until

from workbench import eigen, load_model
from workbench.core.paths import MODELS_DIR, SCENARIOS_DIR
from workbench.gui.eigen_panel import TYRE_SPEEDS
from workbench.gui.model_menu import shipped_model_names
from workbench.gui.plot_views import rides_tyres, run_tyres
from workbench.gui.scenario_menu import USER_SCENARIO
from workbench.gui.serve import serve
from workbench.gui.simulation import model_bodies
from workbench.linearisation.tyre_stability import tyre_stability
from workbench.model.toml_files import resolve_model_path
from workbench.scenario.scenario import Scenario

SPEEDS = np.linspace(0.0, 10.0, 201)


def wait_for(condition, timeout: float = 30.0, interval: float = 0.05):
    """``waiting.wait_for`` with this module's longer default timeout."""
    return wait_until(condition, timeout, interval)



def test_the_menu_lists_the_shipped_models_and_not_the_rider_file():
    """Every name is one ``workbench model NAME`` takes; rider70.toml (a rider) is not one."""
    names = shipped_model_names()
    assert {"benchmark", "road59", "two_mass_skate"} <= set(names)
    assert "rider70" not in names
    assert sorted(names) == list(names)
    for name in names:
        assert resolve_model_path(name) == MODELS_DIR / f"{name}.toml"


def test_pin_the_benchmark_choose_road59_and_the_table_shows_both(presenter):
    """Pin the benchmark (weave 4.29, capsize 6.02 m/s: Meijaard 2007 Table 2, to 0.01),
    choose road59 on the Model menu: the sliders take road59's trail 0.056 m, head angle
    72 deg and rider mass 70 kg; the table's current column is road59's own weave and capsize
    speeds (``workbench.eigen``, to 0.005 m/s), its total mass (80.23 kg against 94 kg) and
    trail; the pinned curves stay on the plot and the ghost is still the benchmark's four
    bodies while the live bicycle is road59's."""
    session = presenter.shared
    menu = session.model_menu
    assert menu.menu.value == "benchmark" and "road59" in menu.menu.options
    wait_for(lambda: session.eigen_result is not None)
    assert session.views.pin.pin()
    road59 = menu.choose("road59")
    assert road59 is not None and road59.name == load_model("road59").name
    pin = session.views.pin
    wait_for(lambda: session.eigen_model is not None and session.eigen_model.name ==
             road59.name and pin.comparison is not None and
             pin.comparison.current_name == road59.name)
    own = eigen(road59, SPEEDS)
    table = pin.comparison
    assert table.row("weave_speed").pinned == pytest.approx(4.29, abs=0.01)
    assert table.row("capsize_speed").pinned == pytest.approx(6.02, abs=0.01)
    assert table.row("weave_speed").current == pytest.approx(own.weave_speed, abs=0.005)
    assert table.row("capsize_speed").current == pytest.approx(own.capsize_speed, abs=0.005)
    assert table.row("total_mass").pinned == pytest.approx(94.0, abs=1e-9)
    assert table.row("total_mass").current == pytest.approx(road59.benchmark.total_mass,
                                                            abs=1e-9)
    assert table.row("total_mass").current == pytest.approx(80.23, abs=0.01)
    assert table.row("trail").difference == pytest.approx(0.056 - 0.08, abs=1e-9)
    wait_for(lambda: f"{own.weave_speed:.2f}" in pin.table.content and
             "94.00" in pin.table.content and "80.23" in pin.table.content)
    assert f"pinned **{load_model('benchmark').name}**" in pin.table.content
    settings = session.simulation.settings
    assert (settings.trail, settings.head_angle_deg, settings.rider_mass) == \
        pytest.approx((0.056, 72.0, 70.0))
    sliders = session.controls.sliders
    wait_for(lambda: math.isclose(sliders["trail"].value, 0.056) and
             math.isclose(sliders["rider_mass"].value, 70.0) and
             not sliders["rider_mass"].disabled)
    assert session.eigen_plot.pinned is not None and len(session.eigen_plot.last_sent) == \
        len(session.eigen_plot.series) + 4  # the pinned curves beside road59's
    assert set(pin.ghost_bodies) == {body.name for body in
                                     model_bodies(load_model("benchmark"))}
    assert len(session.simulation.bodies) > len(pin.ghost_bodies)
    assert menu.menu.value == "road59"


def test_the_skate_bicycle_goes_to_the_eigenvalue_plot_only_and_the_page_says_so(presenter):
    """The two-mass-skate bicycle (Kooijman et al. 2011) has skate wheels the 3D plant cannot
    roll: choosing it leaves the plant's bicycle as it was, shows its eigenvalues (weave
    speed as ``workbench.eigen`` finds it) and says why under the menu; choosing the
    benchmark again puts the plant's eigenvalues back and hides the note; lesson c's skate
    bicycle shows on the menu as if chosen there."""
    session = presenter.shared
    menu = session.model_menu
    wait_for(lambda: session.eigen_result is not None)
    before = session.simulation.model
    skate = menu.choose("two_mass_skate")
    assert skate is not None and session.linear_model is skate
    wait_for(lambda: session.eigen_model is skate)
    assert session.eigen_result.weave_speed == pytest.approx(
        eigen(skate, SPEEDS).weave_speed, abs=0.005)
    assert session.simulation.model is before
    wait_for(lambda: menu.note.visible and "skate wheels" in menu.note.content and
             menu.menu.value == "two_mass_skate")
    menu.choose("benchmark")
    wait_for(lambda: session.linear_model is None and not menu.note.visible and
             session.eigen_model is not skate and session.eigen_model is not None)
    session.lessons.open("c_what_makes_it_stable")  # a lesson's model: the menu follows it
    wait_for(lambda: menu.menu.value == "two_mass_skate" and menu.note.visible)


def test_a_model_file_that_does_not_load_is_one_line_and_nothing_changes(presenter, tmp_path):
    """A broken entry (a model file with an unknown table) is refused with its one-line
    ModelError naming the file in the status line; the bicycle and the menu stay."""
    session = presenter.shared
    menu = session.model_menu
    broken = tmp_path / "broken.toml"
    broken.write_text('name = "broken"\n[wheels]\nradius = 0.3\n')
    menu.entries["broken"] = broken
    before = session.simulation.base_model
    assert menu.choose("broken") is None
    message = session.errors[-1]
    assert "broken.toml" in message and "\n" not in message and "Traceback" not in message
    assert menu.choose("moon") is None
    assert "moon" in session.errors[-1] and "road59" in session.errors[-1]
    assert session.simulation.base_model is before
    menu.menu.value = "broken"  # as the page would: the menu goes back to the bicycle shown
    wait_for(lambda: menu.menu.value == "benchmark")
    wait_for(lambda: "**Refused:**" in session.controls.status.content)


@pytest.mark.slow  # a tyre sweep in a spawned process and the tyre plant live: ~20 s loaded
def test_a_user_scenario_on_tyres_shows_the_tyre_plots_and_tyre_eigenvalues():
    """``workbench.serve(scenario)`` on the shipped road59-on-tyres scenario (its menu entry
    is "Your scenario", a name not among the library's tyre scenarios): the run rides tyres,
    so the tyre-force and slip plots are shown and the tyre plant's eigenvalues (paper §6,
    ``workbench.linearisation.tyre_stability``) come onto the eigenvalue plot; the rolling
    sine-road scenario keeps them hidden. The sweep rides the scenario's own tyres."""
    rolling = Scenario.from_toml(SCENARIOS_DIR / "benchmark_sine_road.toml")
    bench = serve(rolling.with_duration(1.0), port=free_port(), block=False, shared=True)
    try:
        assert not rides_tyres(bench.simulation)
        session = bench.shared
        wait_for(lambda: session.plot_views.shown is not None)
        assert session.plot_views.shown == (False, False)
        assert not session.forces_plot.handle.visible
    finally:
        bench.stop()
    tyres = Scenario.from_toml(SCENARIOS_DIR / "road59_gusts_on_tyres.toml")
    bench = serve(tyres, port=free_port(), block=False, shared=True)
    try:
        session = bench.shared
        assert session.simulation.settings.scenario == USER_SCENARIO
        assert rides_tyres(bench.simulation)
        wait_for(lambda: session.plot_views.shown == (True, False))
        assert session.forces_plot.handle.visible and session.camber_plot.handle.visible
        wait_for(lambda: session.eigen_plot.tyre is not None, timeout=120.0)
        speeds, weave, capsize = session.eigen_plot.tyre
        assert len(speeds) == 20 and np.all(np.isfinite(weave))
        # the sweep rides the scenario's tyres: its [contact.tyre] cornering stiffness of
        # 12 F_z per rad, not the model's [tyres] (the paper's 10.9)
        rear, front = run_tyres(bench.simulation)
        assert rear.cornering_stiffness_per_load == front.cornering_stiffness_per_load == 12.0
        own = tyre_stability(bench.simulation.model, TYRE_SPEEDS, tyres=(rear, front))
        assert weave == pytest.approx(own.tyre_weave.real, rel=1e-12, abs=1e-12)
        assert capsize == pytest.approx(own.tyre_capsize, rel=1e-12, abs=1e-12)
    finally:
        bench.stop()
