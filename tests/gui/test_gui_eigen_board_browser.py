"""The clickable eigenvalue chart in headless Chromium (issue 14: "a click on a speed relaunches
the bicycle there"): tick the checkbox on the page, turn the tab's camera to face the board,
click the page's canvas at the pixel where the chart's 5.2 m/s lies, and the bicycle is
relaunched at that speed with the weave picked. Presenter mode on the linear stand-in plant
(the ``presenter`` fixture: fast); helpers from ``test_gui_browser.py``. With
UPDATE_SCREENSHOT=1 the page is saved as ``docs/eigen_board.png``."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest
import viser.transforms as vtf
from test_gui_browser import CHROMIUM, capture, open_page
from waiting import wait_for

from workbench.gui.eigen_board import CHECKBOX_LABEL, LAYOUT

pytestmark = [pytest.mark.browser, pytest.mark.slow,
              pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="no /usr/bin/chromium")]

SCREENSHOT = Path(__file__).resolve().parents[2] / "docs" / "eigen_board.png"
"""Saved with UPDATE_SCREENSHOT=1: the page facing the board after the click."""
SPEED, REAL = 5.2, -1.6
"""The point clicked: 5.2 m/s, 0.65 1/s below the weave's real part there (-0.95) and 1.4
below the capsize's (-0.22), so the weave is the mode nearest it."""
VIEWPORT = (1500, 640)
"""Wide enough for the 3D view between the two docked panels (440 + 400 px)."""
CAMERA_DISTANCE = 2.1
"""Metres in front of the board's centre: the board (2.88 m) fills most of the canvas's
width (3.5 m at viser's 75 deg vertical field of view), 0.022 m/s of the chart a screen pixel."""


def pixel_of(camera, point: np.ndarray, size: tuple[float, float]) -> np.ndarray:
    """Where ``point`` (world) appears on a canvas of ``size`` (width, height) CSS px seen by
    ``camera`` (viser's camera state as the tab reported it: ``wxyz`` and ``position`` are
    the OpenCV camera pose, x right, y down, z forward; ``fov`` is vertical): a pinhole with
    f = (height / 2) / tan(fov / 2)."""
    rotation = vtf.SO3(np.asarray(camera.wxyz, dtype=float)).as_matrix()
    local = rotation.T @ (point - np.asarray(camera.position, dtype=float))
    focal = size[1] / 2.0 / math.tan(float(camera.fov) / 2.0)
    return np.array([size[0] / 2.0 + focal * local[0] / local[2],
                     size[1] / 2.0 + focal * local[1] / local[2]])


def test_a_click_on_the_board_in_the_page_relaunches_at_that_speed(browser, presenter, pages):
    """Clicked at the projected pixel of (5.2 m/s, -1.6 1/s), the launch speed becomes
    5.2 m/s within two screen pixels of the chart (about 0.045 m/s: the click lands on a
    whole CSS pixel and the page casts its ray from it; the speed is then rounded to 0.01),
    the weave is picked, and the page says both."""
    page = open_page(browser, presenter, viewport=VIEWPORT)
    session = presenter.shared
    board = session.eigen_board
    wait_for(lambda: board.result is not None, timeout=30.0)
    page.get_by_label(CHECKBOX_LABEL).first.dispatch_event("click")
    wait_for(lambda: board.node is not None and board.node.visible, timeout=60.0)
    page.wait_for_function(
        "() => window.__viserMutable && window.__viserMutable.nodeRefFromName"
        "['/eigen_board'] !== undefined", timeout=60_000, polling=250)

    client = next(iter(presenter.server.get_clients().values()))
    centre = np.asarray(LAYOUT.centre, dtype=float)
    eye = centre - CAMERA_DISTANCE * LAYOUT.rotation[:, 2]
    reported = []
    client.camera.on_update(lambda camera: reported.append(
        (camera.position.copy(), camera.look_at.copy())))
    client.camera.up_direction = (0.0, 0.0, 1.0)
    client.camera.position = eye
    client.camera.look_at = centre

    def faces_the_board() -> bool:  # the tab itself reported the new camera
        return any(np.allclose(position, eye, atol=1e-3) and
                   np.allclose(look_at, centre, atol=1e-3) for position, look_at in reported)

    wait_for(faces_the_board, timeout=60.0)
    page.wait_for_timeout(1500)  # a few frames drawn from the new camera
    canvases = page.evaluate("""() => [...document.querySelectorAll('canvas')].map(c => {
        const r = c.getBoundingClientRect(); return [r.left, r.top, r.width, r.height]; })""")
    # the 3D view's canvas (the plots are canvases too): the one of the camera's pixel size
    wanted = (float(client.camera.image_width), float(client.camera.image_height))
    canvas = min(canvases, key=lambda c: abs(c[2] - wanted[0]) + abs(c[3] - wanted[1]))
    size = (canvas[2], canvas[3])
    assert size == pytest.approx(wanted, abs=2.0)
    target = pixel_of(client.camera, LAYOUT.world_point(SPEED, REAL), size)
    step = pixel_of(client.camera, LAYOUT.world_point(SPEED + 1.0, REAL), size) - target
    speed_per_pixel = 1.0 / float(np.hypot(*step))
    assert 0 < target[0] < size[0] and 0 < target[1] < size[1], "the point is off the canvas"
    clicks = []
    board.node.on_click(clicks.append)  # beside the board's own callback: where it landed
    page.mouse.click(canvas[0] + target[0], canvas[1] + target[1])

    wait_for(lambda: board.last_pick is not None, timeout=60.0)
    speed, mode = board.last_pick
    tolerance = 2.0 * speed_per_pixel + 0.005
    assert tolerance < 0.05
    assert speed == pytest.approx(SPEED, abs=tolerance)
    assert clicks[0].screen_pos == pytest.approx(
        (target[0] / size[0], target[1] / size[1]), abs=2.0 / size[1])
    assert mode == "weave"
    wait_for(lambda: session.simulation.settings.launch_speed == speed, timeout=30.0)
    page.wait_for_function(f"() => document.body.innerText.includes('Relaunched at {speed:.2f}"
                           " m/s')", timeout=30_000, polling=250)
    assert session.modes.mode.value == "weave"
    print(f"clicked {speed:.2f} m/s for {SPEED}, {speed_per_pixel:.4f} m/s a pixel")
    if os.environ.get("UPDATE_SCREENSHOT"):
        capture(page, SCREENSHOT)
