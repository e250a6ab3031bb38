"""The clickable eigenvalue chart in the scene (issue 14, "a click on a speed relaunches the
bicycle there"; ``workbench.gui.eigen_board``): the click ray -> chart coordinates mapping,
the drawing's axes where that mapping puts them, the nearest mode, and a click sent over the
websocket as the browser sends it (a ``SceneNodeClickMessage``) relaunching one tab's
bicycle and picking its mode, the board redrawn with the sweep, and a pick during a clip. The browser test is ``test_gui_eigen_board_browser.py``."""

from __future__ import annotations

import math

import numpy as np
import pytest
import viser.transforms as vtf
from gui_stand_in import LinearStandInPlant
from tab_client import TabClient
from waiting import free_port, wait_for

from workbench import load_model
from workbench.gui.app import Workbench, WorkbenchOptions
from workbench.gui.eigen_board import (
    IMAGE_PIXELS,
    LAYOUT,
    OUTSIDE_AXES,
    BoardLayout,
    draw_board,
    nearest_mode,
)
from workbench.gui.eigen_worker import knife_edge_sweep
from workbench.gui.events import SetValue


@pytest.fixture(scope="module")
def sweep():
    return knife_edge_sweep(load_model("benchmark"))


def tilted_layout() -> BoardLayout:
    """A board turned 30 deg about z and tilted 20 deg back, off the origin: no axis of the
    board along a world axis."""
    rotation = vtf.SO3.from_z_radians(math.radians(30.0)).as_matrix() @ \
        vtf.SO3.from_x_radians(math.radians(-70.0)).as_matrix()
    return BoardLayout(centre=(2.0, -1.0, 1.7), rotation=rotation, width=2.4, height=1.5)


@pytest.mark.parametrize("layout", [LAYOUT, tilted_layout()], ids=["default", "tilted"])
@pytest.mark.parametrize("speed, real", [(5.2, -0.8), (0.3, 9.7), (9.9, -9.9), (4.29, 0.0)])
def test_a_ray_through_a_point_of_the_chart_gives_its_speed_and_real_part(layout, speed, real):
    """A ray from each of three cameras through the board's point at (speed, real) gives
    that speed (m/s) and real part (1/s) back to 1e-9: the mapping and its inverse agree."""
    target = layout.world_point(speed, real)
    normal = layout.rotation[:, 2]
    for origin in (target - 4.0 * normal, target + np.array([1.0, -5.0, 0.5]),
                   target + 3.0 * normal + np.array([0.0, 0.0, 2.0])):
        hit = layout.chart_coordinates(origin, (target - origin) * 0.37)
        assert hit is not None
        assert hit[0] == pytest.approx(speed, abs=1e-9)
        assert hit[1] == pytest.approx(real, abs=1e-9)


def test_a_ray_that_misses_the_board_or_its_axes_gives_none():
    """Parallel to the board, pointing away from it, passing beside it, or landing on the
    title above the axes: None."""
    centre = np.array(LAYOUT.centre)
    normal = LAYOUT.rotation[:, 2]
    inside = LAYOUT.world_point(5.0, 0.0)
    assert LAYOUT.chart_coordinates(inside - 3 * normal, normal) is not None
    assert LAYOUT.chart_coordinates(inside - 3 * normal, -normal) is None  # away
    assert LAYOUT.chart_coordinates(inside - 3 * normal, LAYOUT.rotation[:, 0]) is None
    beside = centre + LAYOUT.rotation[:, 0] * (LAYOUT.width * 0.51)
    assert LAYOUT.chart_coordinates(beside - 3 * normal, normal) is None
    title = centre - LAYOUT.rotation[:, 1] * (LAYOUT.height * 0.47)  # near the top edge
    assert LAYOUT.chart_coordinates(title - 3 * normal, normal) is None
    assert LAYOUT.chart_coordinates((math.nan, 0.0, 0.0), normal) is None


def test_the_quaternion_sent_is_the_layouts_rotation():
    """viser places the image by ``wxyz``: it must turn the board frame as ``rotation``."""
    for layout in (LAYOUT, tilted_layout()):
        matrix = vtf.SO3(np.array(layout.wxyz)).as_matrix()
        assert np.allclose(matrix, layout.rotation, atol=1e-12)


def test_the_drawing_puts_its_axes_where_the_mapping_reads_them(sweep):
    """In the drawn image the zero line and the axes' left and bottom edges lie on the pixel
    rows and columns that ``axes_box`` and the data limits give, within one pixel (0.014 m/s
    across, 0.05 1/s up): the chart a click reads is the chart drawn."""
    image = draw_board(sweep).astype(int)
    height, width = image.shape[:2]
    assert (width, height) == IMAGE_PIXELS
    left, bottom, box_width, box_height = LAYOUT.axes_box
    dark = image.sum(axis=2) < 3 * 120

    def row_of(fraction_up: float) -> int:
        return round((1.0 - fraction_up) * height)

    zero_row = row_of(bottom + box_height * (0.0 - LAYOUT.real_range[0]) /
                      (LAYOUT.real_range[1] - LAYOUT.real_range[0]))
    column_at_1 = round((left + box_width * 0.1) * width)  # 1 m/s: no curve near zero
    near = dark[zero_row - 1:zero_row + 2, column_at_1]
    assert near.any(), "no zero line on its row"
    assert not dark[zero_row - 6:zero_row - 3, column_at_1].any()
    left_column = round(left * width)
    assert dark[row_of(bottom + box_height / 2), left_column - 1:left_column + 2].any()
    assert dark[row_of(bottom) - 1:row_of(bottom) + 2, column_at_1].any()


def test_the_mode_nearest_the_click_at_its_speed(sweep):
    """At 3 m/s the weave's real part is about +2.3 1/s and the capsize's -2.6 (Meijaard 2007
    Fig. 3); at 8 m/s the capsize's is just above 0 and the weave's about -2.7."""
    assert nearest_mode(sweep, 3.0, 2.0) == "weave"
    assert nearest_mode(sweep, 3.0, -2.0) == "capsize"
    assert nearest_mode(sweep, 8.0, 0.3) == "capsize"
    assert nearest_mode(sweep, 8.0, -2.5) == "weave"
    assert nearest_mode(sweep, 1.0, -8.0) == "castering"


def click_message(name: str, owner: str, origin, direction) -> dict:
    """The message the browser sends for a click on scene node ``name``."""
    return {"type": "SceneNodeClickMessage", "name": name, "instance_index": None,
            "ray_origin": tuple(float(x) for x in origin),
            "ray_direction": tuple(float(x) for x in direction),
            "screen_pos": (0.5, 0.5), "modifier": None, "owner": owner}


def test_a_click_sent_by_a_tab_relaunches_its_bicycle_and_picks_the_mode(sweep):
    """One tab (its own session) shows the board and clicks it at (3.00 m/s, +2 1/s), then
    at (8.00 m/s, +0.3 1/s): its launch speed becomes 3.00 then 8.00 m/s, its bicycle rides
    at that speed, and the mode menu and mode speed show weave then capsize; a click on the
    title says to click inside the axes. Sent as the browser sends it (``SceneNodeClickMessage``
    over the websocket, with this tab's owner id), so viser's own routing runs."""
    bench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark", course=None,
                                       launch_roll_rate=0.0, publish_rate=20.0),
                      plant_factory=LinearStandInPlant).start()
    tab = TabClient(bench.url)
    try:
        session = wait_for(lambda: next((s for s in bench.sessions.sessions.values()
                                         if s is not None and s.built), None), timeout=30.0)
        board = session.eigen_board
        wait_for(lambda: board.result is not None, timeout=20.0)
        assert board.node is None  # nothing sent before the checkbox
        board.checkbox.value = True
        wait_for(lambda: board.node is not None and board.node.visible, timeout=20.0)
        owner = str(session.target.client_id)
        normal = LAYOUT.rotation[:, 2]
        record = session.views.record.rows  # the speed column (4) of the frames drawn

        def click_at(speed: float, real: float, mode: str) -> None:
            target = LAYOUT.world_point(speed, real)
            origin = target - 5.0 * normal + np.array([0.4, 0.0, 0.3])
            tab.send(click_message("/eigen_board", owner, origin, target - origin))
            wait_for(lambda: board.last_pick is not None and board.last_pick[0] == speed,
                     timeout=10.0)
            assert board.last_pick == (pytest.approx(speed, abs=1e-9), mode)
            wait_for(lambda: session.simulation.settings.launch_speed == speed, timeout=10.0)
            wait_for(lambda: record and abs(record[-1][4] - speed) < 0.05, timeout=10.0)
            wait_for(lambda: session.modes.mode.value == mode, timeout=5.0)
            assert session.modes.speed.value == pytest.approx(speed)
            assert f"{speed:.2f} m/s" in board.picked.content and mode in board.picked.content

        click_at(3.0, 2.0, "weave")
        click_at(8.0, 0.3, "capsize")
        title = np.array(LAYOUT.centre) - LAYOUT.rotation[:, 1] * (LAYOUT.height * 0.47)
        tab.send(click_message("/eigen_board", owner, title - 5.0 * normal, normal))
        wait_for(lambda: board.picked.content == OUTSIDE_AXES, timeout=10.0)
        assert session.simulation.settings.launch_speed == 8.0
        board.checkbox.value = False
        wait_for(lambda: not board.node.visible, timeout=10.0)
    finally:
        tab.close()
        bench.stop()


def test_the_board_follows_the_sweep_and_a_pick_during_a_clip_plays_the_new_mode(presenter):
    """Presenter mode (the shared scene): a trail change redraws the shown board with the new
    sweep (its weave speed moves); a hidden board is not redrawn until it is shown again; a
    pick while the castering clip plays animates the picked weave at the picked speed."""
    session = presenter.shared
    board = session.eigen_board
    wait_for(lambda: board.result is not None, timeout=20.0)
    board.checkbox.value = True
    wait_for(lambda: board.node is not None and board.drawn is board.result, timeout=20.0)
    first, image = board.drawn, board.node.image
    presenter.events.post(SetValue("trail", 0.05))
    wait_for(lambda: board.drawn is not first and board.drawn is session.eigen_result,
             timeout=20.0)
    assert board.drawn.weave_speed != pytest.approx(first.weave_speed, abs=0.05)
    wait_for(lambda: not np.array_equal(board.node.image, image), timeout=10.0)
    board.checkbox.value = False
    shown = board.drawn
    presenter.events.post(SetValue("trail", 0.08))
    wait_for(lambda: session.eigen_result is not shown and board.result is session.eigen_result,
             timeout=20.0)
    assert board.drawn is shown
    board.checkbox.value = True
    wait_for(lambda: board.drawn is session.eigen_result and board.node.visible, timeout=20.0)

    modes = session.modes
    modes.animate("castering", 2.0)
    wait_for(lambda: modes.animating, timeout=10.0)
    board.pick(3.0, 2.0)
    wait_for(lambda: modes.shape is not None and modes.shape.mode == "weave", timeout=10.0)
    assert modes.shape.speed == pytest.approx(3.0) and modes.animating
    wait_for(lambda: "now animated" in board.picked.content, timeout=5.0)
    modes.stop()
