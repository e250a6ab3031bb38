"""Issue 14's leftovers without a browser: the help names every control the page shows and
states the benchmark's weave and capsize speeds; the pinned ghost takes the live bicycle's
lean and steer; a link's settings apply to presenter mode's shared simulation from its first
tab only (a later tab is told why not); the one private read of viser's handshake fails
loudly if viser moves it; lesson c animates the two-mass-skate bicycle's own eigenvector on
a drawing of it; the title fits its logo.

What the page shows is read from the messages a websocket tab receives (``TabClient``) and
from the server's scene handles."""

from __future__ import annotations

import math
import re
import time
from xml.etree import ElementTree

import msgspec
import numpy as np
import pytest
from gui_stand_in import LinearStandInPlant
from tab_client import TabClient
from waiting import free_port
from waiting import wait_for as wait_until

from workbench import load_model
from workbench.core.paths import STATIC_DIR
from workbench.experiments.lessons import lesson_names, load_lesson
from workbench.gui.app import TITLE, Workbench, WorkbenchOptions, help_markdown
from workbench.gui.events import Push, SetValue
from workbench.gui.mode_animation import CLIP_SECONDS
from workbench.gui.root_locus import VIEWS, crossing, root_locus_points
from workbench.gui.sharing import (
    PRESENTER_REFUSED,
    HandshakeUnreadable,
    handshake_path,
    settings_query,
)
from workbench.gui.simulation import Settings
from workbench.reduced.mode_poses import roll_steer_of, rotation_about
from workbench.reduced.modes import mode_shape
from workbench.reduced.whipple import critical_speeds, linear_matrices


def wait_for(condition, timeout: float = 20.0, interval: float = 0.02):
    """``waiting.wait_for`` with this module's longer default timeout."""
    return wait_until(condition, timeout, interval)


def rotation(wxyz) -> np.ndarray:
    w, x, y, z = (float(v) for v in wxyz)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])



# -- a. the help ---------------------------------------------------------------------------
def gui_labels(tab: TabClient) -> tuple[set[str], set[str]]:
    """(labels of every input, button and folder, the panel's tab names) in the messages the
    tab received."""
    labels: set[str] = set()
    tabs: set[str] = set()
    for raw in list(tab.texts):
        try:
            stack = [msgspec.msgpack.decode(raw)]
        except msgspec.DecodeError:
            continue
        while stack:
            item = stack.pop()
            if isinstance(item, list):
                stack.extend(item)
            elif isinstance(item, dict):
                stack.extend(v for v in item.values() if isinstance(v, list | dict))
                kind, props = item.get("type", ""), item.get("props")
                if not (isinstance(kind, str) and kind.startswith("Gui")
                        and isinstance(props, dict)):
                    continue
                if kind == "GuiPanelMessage":
                    tabs.update(props.get("_tab_labels") or ())
                elif isinstance(props.get("label"), str):
                    labels.add(props["label"])
    return labels, tabs


def bare(label: str) -> str:
    """A label without its unit or values in brackets: "Push (10 N, 0.1 s)" -> "Push"."""
    return re.sub(r"\s*\(.*\)$", "", label).strip()


def test_help_names_every_control_the_page_shows():
    """Every button, input, menu, checkbox and folder a tab receives is named in the help
    (bold, or a heading), except each lesson's own check boxes and folders, which the help
    names once as **Answer** and **Check**; each panel tab has a heading."""
    bench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark", course=None,
                                       publish_rate=5.0), plant_factory=LinearStandInPlant
                      ).start()
    try:
        tab = TabClient(bench.url)
        sizes: list[int] = []

        def settled() -> bool:
            labels, tabs = gui_labels(tab)
            sizes.append(len(labels))
            return bool(tabs) and len(sizes) > 10 and sizes[-1] == sizes[-10]

        wait_for(settled, timeout=60.0, interval=0.2)
        labels, tabs = gui_labels(tab)
        tab.close()
    finally:
        bench.stop()
    lesson_titles = {load_lesson(name).title for name in lesson_names()}
    controls = {bare(label) for label in labels if label not in lesson_titles
                and not re.match(r"^(Check|Answer) [a-z]\d+", label)}
    assert {"Push", "Pin this design", "Download CSV", "Mode", "Lesson"} <= controls
    text = help_markdown()
    headings = [line for line in text.splitlines() if line.startswith("#")]
    missing = sorted(name for name in controls if f"**{name}" not in text
                     and not any(name in heading for heading in headings))
    assert not missing, f"static/help.md does not name: {missing}"
    assert "**Answer**" in text and "**Check**" in text
    missing_tabs = sorted(name for name in tabs - {"Help"}
                          if not any(f"{name} tab" in heading for heading in headings))
    assert not missing_tabs, f"static/help.md has no heading for the tabs {missing_tabs}"


def test_help_states_the_weave_and_capsize_speeds_the_model_gives():
    """Meijaard, Papadopoulos, Ruina & Schwab 2007, Table 2: weave 4.292 m/s, capsize
    6.024 m/s for the benchmark; the help's 4.29 and 6.02 are the library's to 0.005 m/s, and
    it says what each means."""
    text = help_markdown()
    weave = re.search(r"\*\*Weave speed, (\d+\.\d+) m/s\*\*", text)
    capsize = re.search(r"\*\*Capsize speed, (\d+\.\d+) m/s\*\*", text)
    assert weave and capsize
    model_weave, model_capsize, _ = critical_speeds(linear_matrices(
        load_model("benchmark").benchmark))
    assert float(weave.group(1)) == pytest.approx(model_weave, abs=0.005)
    assert float(capsize.group(1)) == pytest.approx(model_capsize, abs=0.005)
    assert "self-stable" in text and "grows" in text and "dies away" in text


# -- b. the ghost leans --------------------------------------------------------------------
def test_the_pinned_ghost_takes_the_live_bicycles_lean_and_steer(presenter):
    """Pin the benchmark, push it (50 N for 0.2 s): the ghost's rear-frame and front-frame
    rotations, read from its scene nodes, give the roll and steer the live bicycle's nodes
    give in the same frame (within 0.01 deg), and the roll is no longer zero."""
    session = presenter.shared
    wait_for(lambda: session.eigen_result is not None)
    assert session.views.pin.pin()
    pin = session.views.pin
    wait_for(lambda: pin.ghost_bodies)
    lam = load_model("benchmark").benchmark.lam
    presenter.events.post(Push(50.0, 0.2))

    def read():
        """Ghost and live (roll, steer), read together on viser's event loop."""
        def both():
            ghost = {name: rotation(node.wxyz) @ axes.T
                     for name, (_, axes, node) in pin.ghost_bodies.items()}
            live = {name: session.scene.drawn_rotation(name)
                    for name in ("rear_frame", "front_frame")}
            return (roll_steer_of(ghost["rear_frame"], ghost["front_frame"], lam),
                    roll_steer_of(live["rear_frame"], live["front_frame"], lam))
        return session.write(both)

    def leaning():
        readings = read()
        return readings if abs(readings[1][0]) > math.radians(0.3) else None

    ghost, live = wait_for(leaning, timeout=20.0)
    assert ghost == pytest.approx(live, abs=math.radians(0.01))
    assert abs(ghost[1]) > 0.0


# -- c. links in presenter mode and the private read --------------------------------------
def test_presenter_mode_applies_the_first_tabs_link_and_tells_a_later_tab_why_not():
    bench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark", course=None,
                                       shared=True, publish_rate=20.0),
                      plant_factory=LinearStandInPlant).start()
    tabs = []
    try:
        first = Settings(trail=0.1, head_angle_deg=70.0, launch_speed=6.0)
        tabs.append(TabClient(f"{bench.url}/?{settings_query(first)}"))
        wait_for(lambda: bench.simulation.settings.trail == 0.1 and
                 bench.simulation.settings.head_angle_deg == 70.0 and
                 bench.simulation.settings.launch_speed == 6.0)
        later = Settings(trail=0.05, launch_speed=3.0)
        tabs.append(TabClient(f"{bench.url}/?{settings_query(later)}"))
        sharing = bench.shared.views.sharing
        wait_for(lambda: sharing.refused_links == 1)
        wait_for(lambda: tabs[1].saw("Link not applied"))
        assert not tabs[0].saw("Link not applied")
        assert "presenter mode" in PRESENTER_REFUSED
        time.sleep(0.5)
        assert bench.simulation.settings.trail == 0.1
        assert bench.simulation.settings.launch_speed == 6.0
    finally:
        for tab in tabs:
            tab.close()
        bench.stop()


def test_the_handshake_read_is_where_viser_1_1_1_keeps_it():
    """viser 1.1.1 has no public way to a tab's address (``ClientHandle``: client_id, scene,
    gui, camera, local_storage); ``handshake_path`` reads the private connection table. This
    fails, naming the missing piece, if a viser release moves it."""
    bench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark", course=None,
                                       publish_rate=5.0), plant_factory=LinearStandInPlant
                      ).start()
    try:
        tab = TabClient(f"{bench.url}/?trail=0.1")
        client_id = wait_for(lambda: list(bench.server.get_clients()) or None)[0]
        try:
            path = handshake_path(bench.server, client_id)
        except HandshakeUnreadable as error:
            pytest.fail(f"viser moved the handshake: {error} (see workbench/gui/sharing.py)")
        assert path == "/?trail=0.1"
        tab.close()
    finally:
        bench.stop()

    class NotViser:
        pass

    with pytest.raises(HandshakeUnreadable, match="_websock_server"):
        handshake_path(NotViser(), 0)


# -- d. lesson c animates the skate --------------------------------------------------------
def drawn_roll_steer(drawn: dict[str, np.ndarray], lam: float) -> tuple[float, float]:
    """World roll and steer read back from the drawing's points: the rear skate gives the
    heading, the rear mass the lean, the front skate's turn about the steer axis the steer."""
    rear_skate, front_skate = drawn["skates"]
    contact = 0.5 * (rear_skate[0] + rear_skate[1])
    heading = rear_skate[1] - rear_skate[0]
    yaw = math.atan2(heading[1], heading[0])
    turn_back = rotation_about(np.array([0.0, 0.0, 1.0]), -yaw)
    mass = turn_back @ (drawn["rear"][0][1] - contact)
    roll = math.atan2(-mass[1], mass[2])
    cr, sr = math.cos(roll), math.sin(roll)
    rear = rotation_about(np.array([0.0, 0.0, 1.0]), yaw) @ np.array(
        [[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    front = rear.T @ (front_skate[1] - front_skate[0])
    axis = np.array([-math.sin(lam), 0.0, math.cos(lam)])
    a = np.array([1.0, 0.0, 0.0]) - axis[0] * axis
    b = front / np.linalg.norm(front)
    b = b - float(b @ axis) * axis
    return roll, math.atan2(float(axis @ np.cross(a, b)), float(a @ b))


def test_lesson_c_animates_the_two_mass_skates_own_weave_on_a_drawing_of_it(presenter):
    """Kooijman et al. 2011 (Science 332:339) bicycle, weave at 5 m/s: the eigenvector is the
    skate's (its |steer/roll| from the skate's linear model, not the benchmark's 1.2979);
    the plant's bodies are hidden, the drawing's points give that ratio back within 5 %
    (the issue's tolerance), the page says what is animated, and Stop restores the plant."""
    session = presenter.shared
    session.lessons.open("c_what_makes_it_stable")
    skate = load_model("two_mass_skate")
    wait_for(lambda: session.linear_model is not None)
    modes = session.modes
    modes.animate("weave", 5.0)
    expected = mode_shape(skate.benchmark, 5.0, "weave")
    assert modes.shape.eigenvalue == pytest.approx(expected.eigenvalue)
    assert expected.steer_to_roll == pytest.approx(0.540, abs=0.005)
    assert "Two-mass-skate" in modes.summary.content and "drawing" in modes.summary.content
    wait_for(lambda: modes.drawing is not None and modes.drawing.drawn)
    assert not session.scene.ellipsoids.visible
    assert not any(frame.visible for frame in session.scene.body_frames.values())
    samples = []
    end = time.monotonic() + CLIP_SECONDS + 0.5  # one whole loop of the clip
    while time.monotonic() < end or len(samples) < 100:
        samples.append(drawn_roll_steer(dict(modes.drawing.drawn), skate.benchmark.lam))
        time.sleep(1 / 40)
    roll, steer = np.abs(np.array(samples)).max(axis=0)
    assert np.ptp(np.array(samples), axis=0).min() > math.radians(3.0)  # both move
    assert steer / roll == pytest.approx(expected.steer_to_roll, rel=0.05)
    modes.stop()
    wait_for(lambda: modes.drawing is None and not session.scene.held)
    assert session.scene.ellipsoids.visible
    assert all(frame.visible for frame in session.scene.body_frames.values())
    session.lessons.open("a_self_stability")
    presenter.events.post(SetValue("launch_speed", 5.0))


# -- e. the title fits ---------------------------------------------------------------------
def test_the_title_is_drawn_whole_inside_the_logo():
    """The titlebar shows ``static/logo.svg``: its text is the title, laid out to a fixed
    length (``textLength``) that ends inside the image's width, so no font cuts it."""
    root = ElementTree.parse(STATIC_DIR / "logo.svg").getroot()
    text = root.find("{http://www.w3.org/2000/svg}text")
    assert text is not None and text.text == TITLE
    width = float(root.get("viewBox").split()[2])
    assert float(text.get("x")) + float(text.get("textLength")) <= width - 4


# -- f. the root locus ---------------------------------------------------------------------
def test_the_root_locus_replaces_the_frequency_plot_and_crosses_at_the_critical_speeds(
        presenter):
    """Meijaard et al. 2007, Table 2 (benchmark): the weave pair's real part is zero at the
    weave speed 4.292 m/s and the capsize root's at the capsize speed 6.024 m/s; on the root
    locus those are the points on the imaginary axis (within 0.02 1/s). Choosing the view
    hides the frequency plot and shows the drawing; choosing back restores it."""
    session = presenter.shared
    wait_for(lambda: session.eigen_result is not None)
    result = session.eigen_result
    assert result.weave_speed == pytest.approx(4.292, abs=0.005)
    assert result.capsize_speed == pytest.approx(6.024, abs=0.005)
    weave = crossing(result, 0, result.weave_speed)
    capsize = crossing(result, 2, result.capsize_speed)
    assert abs(weave.real) < 0.02 and abs(weave.imag) > 1.0  # an oscillation
    assert abs(capsize.real) < 0.02 and capsize.imag == 0.0
    real, _, speed = root_locus_points(result)
    assert real.size == 4 * len(result.speeds) and set(np.unique(speed)) == \
        set(result.speeds.astype(float))
    view = session.root_locus
    view.show(VIEWS[1])
    wait_for(lambda: view.drawn is result and not session.eigen_panel.frequency.handle.visible
             and view.image.visible)
    assert view.image.image.shape[0] > 200 and view.image.image.min() < 100  # drawn
    view.show(VIEWS[0])
    wait_for(lambda: session.eigen_panel.frequency.handle.visible and not view.image.visible)
