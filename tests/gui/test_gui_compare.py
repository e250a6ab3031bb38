"""Issue 14 parts 4-6 without a browser: the pinned design (curves, ghost, table), the push's
size, its arrow and the roll it gives against the linear model, the wind readout, the side
view, the plots that apply, the share link (built, parsed and applied on connect through the
websocket handshake) and the run's CSV. The browser sequences are in
``test_gui_compare_browser.py``."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from gui_stand_in import LinearStandInPlant
from tab_client import TabClient
from waiting import free_port
from waiting import wait_for as wait_until

from workbench import load_model
from workbench.core.errors import ModelError
from workbench.gui.app import Workbench, WorkbenchOptions
from workbench.gui.events import Push, SetValue
from workbench.gui.geometry_view import geometry_caption, side_view
from workbench.gui.plot_views import applies
from workbench.gui.push_view import PushSize, push_arrow
from workbench.gui.run_record import COLUMNS
from workbench.gui.sharing import (
    link_query,
    settings_events,
    settings_query,
    share_link,
    split_model,
)
from workbench.gui.simulation import SELF_STABILITY, STEP_STEER, Settings, Simulation
from workbench.gui.wind_view import wind_readout
from workbench.model.edits import geometry_of
from workbench.model.geometry import geometry_from_benchmark
from workbench.reduced.push_response import push_response


def wait_for(condition, timeout: float = 20.0, interval: float = 0.05):
    """``waiting.wait_for`` with this module's longer default timeout."""
    return wait_until(condition, timeout, interval)



def test_a_50_n_push_rolls_the_gui_bicycle_as_much_as_the_linear_model_predicts():
    """Issue 14 "What it must show": a 50 N push for 0.1 s on the GUI's default bicycle
    (road59, the multibody rolling plant of Self-stability) at 5 m/s, launched upright with no
    roll rate: the largest roll over the next 2 s is the linearised Whipple model's
    (Meijaard 2007, ``push_response``: an impulse response of M q'' + v C1 q' + K q = f)
    within 20 % (measured: 0.778 deg against 0.809 deg, 4 %), and to the same side."""
    model = load_model("road59")
    trail, head = geometry_of(model)
    simulation = Simulation(model, settings=Settings(
        scenario=SELF_STABILITY, trail=trail, head_angle_deg=head, launch_speed=5.0,
        rider_mass=70.0, launch_roll_rate=0.0))
    simulation.step(100)
    simulation.apply(Push(50.0, 0.1))
    start, times, rolls = simulation.time, [], []
    while simulation.time - start < 2.0:
        simulation.step(10)
        times.append(simulation.time - start)
        rolls.append(simulation.plant.roll)
    rolls = np.array(rolls)
    linear = push_response(model.benchmark, 5.0, 50.0, 0.1, np.array(times))
    measured = float(np.max(np.abs(rolls)))
    assert measured == pytest.approx(linear.peak_roll, rel=0.20)
    assert math.degrees(measured) > 0.5  # visible, unlike the old 10 N push's 0.2 deg
    assert np.sign(rolls[np.argmax(np.abs(rolls))]) == np.sign(
        linear.roll[np.argmax(np.abs(linear.roll))])


def test_push_size_is_checked_at_the_edge_and_labels_the_button():
    assert PushSize.checked(50, 0.2).label == "Push (50 N, 0.2 s)"
    assert PushSize.checked(10.0, 0.1).label == "Push (10 N, 0.1 s)"  # the old label
    for force, duration, field in ((500, 0.1, "push_force"), (0, 0.1, "push_force"),
                                   (50, 0.0, "push_duration"), ("x", 0.1, "push_force"),
                                   (50, float("nan"), "push_duration")):
        with pytest.raises(ModelError) as error:
            PushSize.checked(force, duration)
        assert error.value.field == field


def test_the_push_arrow_ends_at_the_centre_of_mass_along_the_push():
    """Heading +y (yaw 90 deg), a leftward push is along -x: the arrow comes from +x."""
    points = push_arrow(np.array([0.5, 0.0, 1.0]), math.pi / 2, 50.0)[0]
    assert points[1] == pytest.approx([0.5, 0.0, 1.0])
    direction = (points[1] - points[0]) / np.linalg.norm(points[1] - points[0])
    assert direction == pytest.approx([-1.0, 0.0, 0.0], abs=1e-12)


def test_the_push_inputs_set_the_next_push_and_the_arrow_shows_while_it_acts(presenter):
    session = presenter.shared
    assert session.views.push.set_size(50.0, 0.5)
    wait_for(lambda: session.controls.push.label == "Push (50 N, 0.5 s)")
    assert not session.views.push.set_size(900.0, 0.5)  # refused, said, the inputs go back
    assert "push_force" in session.errors[-1]
    assert session.controls.push_force == 50.0
    presenter.events.post(Push(session.controls.push_force, session.controls.push_duration))
    wait_for(lambda: session.views.push.arrow.visible, timeout=5.0)
    wait_for(lambda: not session.views.push.arrow.visible, timeout=5.0)


def test_pinning_keeps_the_pinned_curves_and_a_table_of_the_differences(presenter):
    """Pin the benchmark (weave 4.29, capsize 6.02 m/s: Meijaard 2007 Table 2), move the trail
    to 0.12 m: the eigenvalue plot carries four more series (the pinned curves, dashed), whose
    data are the pinned sweep's, beside the new ones; the table's trail row changes by
    +0.040 m; the ghost is in the scene; Unpin removes curves, ghost and table."""
    session = presenter.shared
    wait_for(lambda: session.eigen_result is not None)
    pinned = session.eigen_result
    assert session.views.pin.pin()
    presenter.events.post(SetValue("trail", 0.12))
    wait_for(lambda: session.eigen_model is not None and
             math.isclose(session.eigen_model.benchmark.c, 0.12) and
             "0.120" in session.views.pin.table.content)
    plot = session.eigen_plot
    wait_for(lambda: len(plot.handle.series) == 15 and len(plot.last_sent) == 15 and
             plot.result is session.eigen_result)
    assert [tuple(s["dash"]) for s in plot.handle.series[-4:]] == [(6.0, 4.0)] * 4
    speeds, current, pinned_weave = plot.last_sent[0], plot.last_sent[1], plot.last_sent[11]
    assert pinned_weave == pytest.approx(np.interp(speeds, pinned.speeds,
                                                   pinned.eigenvalues.real[:, 0]))
    assert np.max(np.abs(current - pinned_weave)) > 0.1  # two different designs shown
    table = session.views.pin.table.content
    assert "| Trail (m) | 0.080 | 0.120 | +0.040 |" in table
    assert "| Weave speed (m/s) | 4.29 |" in table
    assert session.views.pin.ghost is not None
    session.views.pin.unpin()
    wait_for(lambda: len(plot.handle.series) == len(plot.series)
             and session.views.pin.ghost is None)
    assert "Pin this design" in session.views.pin.table.content


def test_the_wind_readout_names_head_tail_and_crosswind():
    """Settings' bearing is where the wind blows from, clockwise from north; heading 0 is
    east (``workbench.core.frames``): from 90 deg is a headwind, the issue's surprise."""
    assert wind_readout(5.0, 90.0, 0.0, True) == \
        "Wind 5.0 m/s from 90 deg: headwind 5.0 m/s, no crosswind"
    assert "tailwind 5.0 m/s" in wind_readout(5.0, 270.0, 0.0, True)
    assert wind_readout(5.0, 90.0, 0.0, False) == "Wind: not modelled in this scenario"


def test_the_side_view_and_its_caption_follow_the_models_geometry():
    """Wheelbase 1.02 m, trail 0.08 m, head angle 72 deg (Meijaard 2007 Table 1); fork offset
    rF sin(lam) - c cos(lam) = 0.35 sin 18 deg - 0.08 cos 18 deg = 0.032 m."""
    geometry = geometry_from_benchmark(load_model("benchmark").benchmark)
    assert geometry_caption(geometry) == ("Wheelbase **1.020 m**, trail **0.080 m**, head angle "
                                          "**72.0 deg**, fork offset **0.032 m**")
    image = side_view(load_model("benchmark"))
    assert image.ndim == 3 and image.shape[2] == 3 and image.dtype == np.uint8
    assert image.min() < 100  # something is drawn


def test_only_the_plots_that_apply_are_shown(presenter):
    assert not applies("forces_plot", tyres=False, course=True)
    assert applies("camber_plot", tyres=True, course=False)
    assert not applies("course_plot", tyres=True, course=False)
    assert applies("course_plot", tyres=True, course=True)
    session = presenter.shared
    wait_for(lambda: session.plot_views.shown is not None)
    assert session.plot_views.shown == (False, False)  # Self-stability rolls, no course
    assert not session.forces_plot.handle.visible and not session.course_plot.handle.visible
    assert session.roll_steer.handle.visible
    session.plot_views.set_fixed_scale(True)
    assert tuple(session.roll_steer.handle.scales["y"]["range"]) == (-10.0, 10.0)


def test_the_share_link_round_trips_the_settings():
    """Settings -> link -> the events that make a default session's settings those again."""
    wanted = Settings(scenario=STEP_STEER, trail=0.115, head_angle_deg=70.5, launch_speed=6.3,
                      wind_speed=4.5, wind_from_deg=135.0, power=250.0, rider_mass=80.0,
                      cda=0.3)
    link = share_link("http://127.0.0.1:8080", wanted)
    assert link.startswith("http://127.0.0.1:8080/?websocket=ws%3A%2F%2F127.0.0.1%3A8080")
    start = Settings()
    settings = start
    for event in settings_events(link_query(link), start):
        settings = settings.with_value(event.field, event.value)
    assert settings == wanted
    assert link_query("http://x/?trail=0.1") == "trail=0.1"


@pytest.mark.parametrize("query,field", [("trail=9", "trail"), ("colour=red", "colour"),
                                         ("scenario=Moon", "scenario"), ("cda=nan", "cda")])
def test_a_bad_link_is_one_clear_error_and_applies_nothing(query, field):
    with pytest.raises(ModelError) as error:
        settings_events(query + "&launch_speed=7", Settings())
    assert error.value.field == field


def test_a_tab_opened_with_a_link_starts_with_its_settings():
    """The websocket handshake carries the link's query (viser's ``?websocket=`` parameter):
    the tab's session applies it on connect."""
    bench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark", course=None,
                                       publish_rate=20.0), plant_factory=LinearStandInPlant
                      ).start()
    try:
        wanted = Settings(trail=0.1, head_angle_deg=70.0, launch_speed=6.0)
        tab = TabClient(f"{bench.url}/?{settings_query(wanted)}")
        session = wait_for(lambda: next(iter(s for s in bench.sessions.sessions.values()
                                             if s is not None), None))
        wait_for(lambda: session.simulation.settings.trail == 0.1 and
                 session.simulation.settings.head_angle_deg == 70.0 and
                 session.simulation.settings.launch_speed == 6.0)
        wait_for(lambda: "trail%3D0.1%26" in session.views.sharing.link.value)
        tab.close()
    finally:
        bench.stop()


def test_a_link_carries_the_model_menus_bicycle_and_reopens_it():
    """The link names the Model menu's entry (``model=benchmark``) before the settings; a
    tab opened with it on a server started on road59 gets the benchmark bicycle with the
    link's trail, head angle and speed (applied after the model's own geometry), and its own
    link names the benchmark; a link naming a model not on the menu is one line naming the
    field, and nothing of it is applied."""
    wanted = Settings(trail=0.1, head_angle_deg=70.0, launch_speed=6.0)
    link = share_link("http://127.0.0.1:8080", wanted, "benchmark")
    assert split_model(link_query(link)) == ("benchmark", settings_query(wanted))
    bench = Workbench(WorkbenchOptions(port=free_port(), model="road59", course=None,
                                       publish_rate=20.0), plant_factory=LinearStandInPlant
                      ).start()
    tabs = []
    try:
        tabs.append(TabClient(f"{bench.url}/?{link_query(link)}"))
        session = wait_for(lambda: next(iter(s for s in bench.sessions.sessions.values()
                                             if s is not None), None))
        wait_for(lambda: session.simulation.base_model.name == load_model("benchmark").name
                 and session.simulation.settings.trail == 0.1
                 and session.simulation.settings.head_angle_deg == 70.0
                 and session.simulation.settings.launch_speed == 6.0)
        wait_for(lambda: "model%3Dbenchmark%26" in session.views.sharing.link.value)
        trail = session.simulation.settings.trail
        assert not session.views.sharing.apply_query("model=moon&trail=0.07")
        assert any("field 'model'" in error and "moon" in error for error in session.errors)
        time.sleep(0.3)
        assert session.simulation.settings.trail == trail
    finally:
        for tab in tabs:
            tab.close()
        bench.stop()


def test_the_csv_has_the_runs_columns_since_the_last_reset(presenter):
    session = presenter.shared
    wait_for(lambda: len(session.views.record.rows) > 10)
    lines = session.views.record.to_csv().decode().splitlines()
    assert lines[0].split(",") == list(COLUMNS)
    rows = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    assert np.all(np.diff(rows[:, 0]) > 0)  # time advances
    assert rows[-1, COLUMNS.index("speed_m_s")] == pytest.approx(5.0, abs=0.5)
