"""Issue 14 parts 1-3 on the server, without a browser: the Lessons tab sets the workbench up
and checks answers, the mode animation drives the 3D bodies through the eigenvector, and the
eigenvalue view shows imaginary parts, the self-stable band and what the speeds mean.

One presenter-mode workbench on the linear stand-in plant (``gui_stand_in``) for the module;
what the page shows is read from the server's GUI and scene handles."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from gui_stand_in import LinearStandInPlant
from waiting import free_port
from waiting import wait_for as wait_until

from workbench import load_model
from workbench.components.tyre import TyreParameters
from workbench.experiments.lessons import lesson_names, load_lesson
from workbench.gui.app import Workbench, WorkbenchOptions
from workbench.gui.eigen_panel import speed_meanings
from workbench.gui.events import SetModel
from workbench.gui.mode_animation import ROLL_AMPLITUDE_DEG
from workbench.gui.plots import Y_RANGE
from workbench.reduced.mode_poses import roll_steer_of
from workbench.reduced.whipple import eigen


def wait_for(condition, timeout: float = 20.0, interval: float = 0.02):
    """``waiting.wait_for`` with this module's longer default timeout."""
    return wait_until(condition, timeout, interval)


WEAVE_STEER_TO_ROLL = 1.2979
"""|steer / roll| of the benchmark's weave at 5 m/s (docs/teaching.md, from the eigenvector of
Meijaard 2007's published matrices: eigenvalue -0.7753 + 4.4649i, Table 2)."""


@pytest.fixture(scope="module")
def bench():
    workbench = Workbench(WorkbenchOptions(port=free_port(), model="road59", course=None,
                                           shared=True, publish_rate=20.0),
                          plant_factory=LinearStandInPlant).start()
    yield workbench
    workbench.stop()


@pytest.fixture
def fresh_bench():
    """A bench of its own: the module's bench carries the lessons' models and settings from
    the tests before, whose later rebuilds replace the sweep the tyre result belongs to."""
    workbench = Workbench(WorkbenchOptions(port=free_port(), model="road59", course=None,
                                           shared=True, publish_rate=20.0),
                          plant_factory=LinearStandInPlant).start()
    yield workbench
    workbench.stop()


def test_every_lesson_sets_up_its_scenario_model_and_settings(bench):
    """Opening each lesson posts its model, scenario and settings; the simulation applies them
    and the Scenario menu shows the scenario (the two-mass-skate lesson's model goes to the
    eigenvalue plot only: its skate wheels cannot roll in the 3D plant). The time trial needs
    a course, which this bench has not: its lesson is refused with the clear message instead."""
    tab = bench.shared.lessons
    assert len(tab.lessons) == len(lesson_names()) >= 6
    for name in lesson_names():
        lesson = load_lesson(name)
        errors = len(bench.shared.errors)
        tab.open(name)
        if lesson.scenario == "Time trial":
            # Any later message may follow it (the stand-in plant cannot draw a tyre
            # lesson's rig, and that message can come late while kernels compile).
            wait_for(lambda: any("course" in e for e in bench.shared.errors[errors:]))
            continue
        wait_for(lambda: bench.simulation.settings.scenario == lesson.scenario)
        wait_for(lambda: bench.shared.controls.scenario.value == lesson.scenario)  # the menu
        for field, value in lesson.settings.items():
            wait_for(lambda: getattr(bench.simulation.settings, field) == pytest.approx(value))
        if name.startswith("c_"):
            wait_for(lambda: bench.shared.eigen_model is not None and
                     bench.shared.eigen_model.benchmark.is_skate("R"), timeout=60.0)
            time.sleep(1.0)  # the scenario's reset after it does not take the plot back
            assert bench.shared.eigen_model.benchmark.is_skate("R")
            assert "linear model only" in tab.note.content
            assert bench.simulation.model.benchmark.rR > 0  # the plant kept its bicycle
        else:
            wait_for(lambda: bench.simulation.model.name == load_model(lesson.model).name)
        assert tab.folders[name].visible
        assert sum(folder.visible for folder in tab.folders.values()) == 1


def test_a_check_is_right_on_the_measured_value_and_wrong_two_tolerances_away(bench):
    """Lesson (a): the weave speed is measured by the library (Meijaard 2007 Table 2:
    4.2924 m/s) and the verdict shows it beside the published figure and its source."""
    tab = bench.shared.lessons
    tab.open("a_self_stability")
    check = tab.checks["a1"]
    measured = tab.measure("a1")
    assert measured == pytest.approx(4.29238253634111, abs=1e-6)
    right = tab.check("a1", measured)
    assert right.correct
    wait_for(lambda: "**Right**" in tab.verdicts["a1"].content)
    assert check.source in tab.verdicts["a1"].content and "4.292" in tab.verdicts["a1"].content
    wrong = tab.check("a1", measured + 2 * check.tolerance)
    assert not wrong.correct
    wait_for(lambda: "**Not quite**" in tab.verdicts["a1"].content)


def test_setting_a_model_launches_it_with_its_own_geometry(bench):
    """``SetModel`` makes the lesson's bicycle the simulation's, with its trail and head angle
    on the sliders (the benchmark: 0.08 m and 72 deg, Meijaard 2007 Table 1)."""
    bench.events.post(SetModel(load_model("benchmark")))
    wait_for(lambda: bench.simulation.model.name == load_model("benchmark").name)
    settings = bench.simulation.settings
    assert settings.trail == pytest.approx(0.08) and settings.head_angle_deg == pytest.approx(72)
    assert bench.simulation.model.rider is None


def test_weave_animation_moves_roll_and_steer_in_the_eigenvector_ratio(bench):
    """Animate on the weave at 5 m/s pauses the simulation and drives the drawn rear and front
    frames: roll and steer, read back from the scene's rotations, both move, and the ratio of
    their amplitudes is the eigenvector's |steer/roll| = 1.2979 within 5 %. Stop resumes."""
    bench.events.post(SetModel(load_model("benchmark")))
    wait_for(lambda: bench.simulation.model.name == load_model("benchmark").name)
    wait_for(lambda: {b.name for b in bench.shared.scene.bodies} == {
        "rear_frame", "front_frame", "rear_wheel", "front_wheel"})
    modes, scene = bench.shared.modes, bench.shared.scene
    lam = bench.simulation.model.benchmark.lam
    modes.animate("weave", 5.0)
    assert modes.shape.steer_to_roll == pytest.approx(WEAVE_STEER_TO_ROLL, abs=1e-4)
    wait_for(lambda: bench.loop.paused)
    samples = []
    amplitude = math.radians(ROLL_AMPLITUDE_DEG)

    def peaks_seen() -> bool:
        """At least one period of the slowed clip (2 s) read back, and its peaks among the
        samples: on a loaded machine a frame can come late and a peak be missed, so the
        reading goes on (up to 15 s) until the largest roll is the clip's."""
        roll_peak = np.abs(np.array(samples))[:, 0].max()
        return len(samples) > 120 and roll_peak >= 0.97 * amplitude

    deadline = time.monotonic() + 15.0
    while time.monotonic() < deadline and not (samples and peaks_seen()):
        samples.append(roll_steer_of(scene.drawn_rotation("rear_frame"),
                                     scene.drawn_rotation("front_frame"), lam))
        time.sleep(1 / 60)
    roll, steer = np.abs(np.array(samples)).max(axis=0)
    assert roll == pytest.approx(math.radians(ROLL_AMPLITUDE_DEG), rel=0.05)
    assert np.ptp(np.array(samples), axis=0).min() > math.radians(5.0)  # both move
    assert steer / roll == pytest.approx(WEAVE_STEER_TO_ROLL, rel=0.05)
    assert "0.711 Hz" in modes.summary.content and "damping ratio 0.171" in \
        modes.summary.content and "halves in 0.89 s" in modes.summary.content
    modes.stop()
    wait_for(lambda: not bench.loop.paused and not scene.held)


def test_eigenvalue_view_has_frequencies_the_band_and_the_meanings(bench):
    """The benchmark's sweep: the self-stable band 4.29-6.02 m/s is shaded on both plots (the
    band series is set exactly there), the frequency plot holds the weave's |Im| / 2 pi
    (0.711 Hz at 5 m/s, Meijaard 2007 Table 2), and "none" is explained."""
    benchmark = load_model("benchmark")
    bench.events.post(SetModel(benchmark))
    wait_for(lambda: bench.shared.eigen_model is benchmark, timeout=60.0)
    shared = bench.shared
    wait_for(lambda: "4.29 m/s" in shared.eigen_panel.meanings.content)
    columns = shared.eigen_plot.last_sent
    speeds, band = columns[0], columns[8]
    shaded = speeds[band == Y_RANGE[1]]
    assert np.all(np.isfinite(band)) and set(band) == set(Y_RANGE)  # uPlot draws NaN, no gap
    assert shaded.min() == pytest.approx(4.2924, abs=1e-3)
    assert shaded.max() == pytest.approx(6.0243, abs=1e-3)
    frequency = shared.eigen_panel.frequency.last_sent
    k = int(np.argmin(np.abs(frequency[0] - 5.0)))
    assert frequency[1][k] == pytest.approx(4.46486771378823 / (2 * math.pi), abs=1e-3)
    # the benchmark with its wheels' spin cancelled (lesson c): the weave grows at every
    # speed (docs/teaching.md: +1.9471 +- 1.1105i at 5 m/s), so there is no weave speed
    spinless = eigen(load_model("benchmark").benchmark, np.linspace(0, 10, 201),
                     wheel_spin=False)
    text = speed_meanings(spinless)
    assert "**Weave speed none**: the weave grows at every speed" in text
    assert "Never self-stable" in text
    negative = eigen(load_model("benchmark").benchmark.replace(c=-0.02),
                     np.linspace(0, 10, 201))
    assert "capsize mode (a slow lean) grows wherever" in speed_meanings(negative)


def test_relaunch_at_a_typed_speed(bench):
    """The relaunch box and button (viser reports no clicks on a uPlot) relaunch there."""
    panel = bench.shared.eigen_panel
    panel.relaunch_speed.value = 4.6
    panel.relaunch_at_typed_speed()
    wait_for(lambda: bench.simulation.settings.launch_speed == pytest.approx(4.6))


def test_tyre_plant_eigenvalues_join_the_plot_from_their_own_worker(fresh_bench):
    """In a tyre scenario the session's tyre worker linearises the tyre plant
    (``tyre_stability`` at 20 speeds) and the plot gains its weave and capsize real parts and
    the text its critical speeds. On the paper's tyres the benchmark's weave speed moves up
    from the knife edge's 4.2924 m/s (weave less stable on tyres: Adv. Mech. Eng. 2015, doi
    10.1177/1687814015622596, as ``workbench tyre-stability`` reports)."""
    bench = fresh_bench
    benchmark = load_model("benchmark")
    bench.events.post(SetModel(benchmark))
    shared = bench.shared
    # The model the page shows once the switch has settled (the settings it carries may
    # rebuild it once more): the tyre sweep is drawn only for the model of the current sweep.
    model = wait_for(lambda: shared.eigen_model if shared.eigen_model is not None
                     and shared.eigen_model is bench.simulation.model
                     and shared.eigen_model.name == benchmark.name else None, timeout=60.0)
    shared.tyre_worker.submit(model, (TyreParameters(), TyreParameters()))  # the paper's
    wait_for(lambda: shared.eigen_panel.frequency.tyre is not None, timeout=60.0)
    tyre = shared.eigen_panel.frequency.tyre
    assert tyre.rolling_weave_speed == pytest.approx(4.2924, abs=1e-3)
    assert 4.5 < tyre.tyre_weave_speed < 5.5
    wait_for(lambda: shared.eigen_plot.tyre is not None)
    speeds, weave = shared.eigen_plot.last_sent[0], shared.eigen_plot.last_sent[9]
    assert np.all(np.isfinite(weave[(speeds >= 1.0) & (speeds <= 10.0)]))
    wait_for(lambda: f"weave speed {tyre.tyre_weave_speed:.2f} m/s"
             in shared.eigen_panel.meanings.content)
