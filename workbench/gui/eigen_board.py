"""A clickable eigenvalue chart standing in the 3D scene: click a speed to relaunch the
bicycle there and pick the mode nearest the click for the mode animation.

viser 1.1.1's uPlot plots report no clicks or cursor (``uplot.Cursor_Bind`` takes browser-side
JavaScript only, and the client sends no message for a plot), but a click on a scene node
comes back as a ``SceneNodePointerEvent`` carrying the click's ray in world coordinates. So the
same sweep the eigenvalue plot shows (real parts against speed, weave and capsize speeds
marked, the self-stable band shaded) is drawn with matplotlib (Agg, on the side view's drawing
thread ``geometry_view.DRAWER``) into an image, and that image is a board in the scene
(``add_image``), fixed beside the bicycle (at the scene's root, so it stays beside a followed
bicycle). A click's ray is intersected with the board's plane and the hit turned into
(speed, real part) in the chart's axes (``BoardLayout.chart_coordinates``, pure geometry).

The speed relaunches the bicycle through the speed box's own path
(``EigenPanel.relaunch_at``: ``SetValue("launch_speed", v)``); the mode whose real part at
that speed is nearest the click (``nearest_mode``, read from the library's sweep) is set in
the mode menu and the mode-speed box (and animated at once if a clip is playing, as the
Animate button would). Nothing is drawn or sent until the checkbox first shows the board.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import viser
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import NDArray

from ..reduced.modes import MODE_COLUMNS
from ..reduced.whipple import EigenResult
from .eigen_worker import EIGEN_SPEEDS
from .geometry_view import DRAWER
from .plots import SERIES_COLOURS, Y_RANGE
from .slider_limits import LIMITS

CHECKBOX_LABEL = "Clickable chart in the scene"
IMAGE_PIXELS = (800, 500)
"""Width and height of the chart image (px): 8 x 5 inches at 100 dpi."""
DPI = 100
ZERO_LINE_COLOUR = "#404040"
BAND_COLOUR = "#2ca02c"
COLUMN_MODES = {column: mode for mode, column in MODE_COLUMNS.items()} | {1: "weave"}
"""The mode of each column of the sweep (weave, weave, capsize, castering)."""


def _rotation_about_x(angle: float) -> NDArray[np.float64]:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


@dataclass(frozen=True)
class BoardLayout:
    """Where the board stands and where its chart's axes lie on it.

    The board is viser's image plane: in its own frame the image spans x (across, to the
    right) and y (down the image), centred on the origin, facing +z. ``rotation`` turns that
    frame into world axes (default: a rotation of -90 deg about x, so the image stands
    upright in the world x-z plane, read from -y, the default camera's side, with the speed
    axis along world x, forward). ``axes_box`` is the chart's plotting area as matplotlib's
    (left, bottom, width, height) fractions of the figure; ``speed_range`` (m/s) and
    ``real_range`` (1/s) are its data limits."""

    centre: tuple[float, float, float] = (0.5, 1.8, 2.4)
    rotation: NDArray[np.float64] = field(
        default_factory=lambda: _rotation_about_x(-math.pi / 2))
    width: float = 2.88
    height: float = 1.8
    axes_box: tuple[float, float, float, float] = (0.105, 0.13, 0.855, 0.78)
    speed_range: tuple[float, float] = (float(EIGEN_SPEEDS[0]), float(EIGEN_SPEEDS[-1]))
    real_range: tuple[float, float] = Y_RANGE

    @property
    def wxyz(self) -> tuple[float, float, float, float]:
        """``rotation`` as viser's (w, x, y, z) quaternion (a rotation of angle a about x
        is (cos a/2, sin a/2, 0, 0); general matrices by Shepperd's method)."""
        m = self.rotation
        w = math.sqrt(max(0.0, 1.0 + m[0, 0] + m[1, 1] + m[2, 2])) / 2.0
        if w > 1e-6:
            return (w, (m[2, 1] - m[1, 2]) / (4 * w), (m[0, 2] - m[2, 0]) / (4 * w),
                    (m[1, 0] - m[0, 1]) / (4 * w))
        x = math.sqrt(max(0.0, 1.0 + m[0, 0] - m[1, 1] - m[2, 2])) / 2.0
        return (0.0, x, (m[0, 1] + m[1, 0]) / (4 * x), (m[0, 2] + m[2, 0]) / (4 * x))

    def chart_coordinates(self, ray_origin: Sequence[float], ray_direction: Sequence[float]
                          ) -> tuple[float, float] | None:
        """(speed in m/s, real part in 1/s) where the ray ``ray_origin + t ray_direction``
        (t > 0, world coordinates) meets the chart, or None when it misses the board (parallel
        to it, pointing away, or outside it) or lands outside the chart's axes (on a label).

        The hit is p = o + t d with t = n.(c - o) / n.d (n the board's normal, c its centre);
        its board coordinates (x, y) = R^T (p - c) give figure fractions u = x / width + 1/2
        across and f = 1/2 - y / height up, and the axes' linear scales give the data."""
        origin = np.asarray(ray_origin, dtype=float)
        direction = np.asarray(ray_direction, dtype=float)
        centre = np.asarray(self.centre, dtype=float)
        normal = self.rotation[:, 2]
        across = float(normal @ direction)
        if not (np.all(np.isfinite(origin)) and np.all(np.isfinite(direction))) or \
                abs(across) < 1e-12:
            return None
        t = float(normal @ (centre - origin)) / across
        if t <= 0.0:
            return None
        local = self.rotation.T @ (origin + t * direction - centre)
        u = local[0] / self.width + 0.5
        up = 0.5 - local[1] / self.height
        left, bottom, box_width, box_height = self.axes_box
        a = (u - left) / box_width
        b = (up - bottom) / box_height
        if not (0.0 <= a <= 1.0 and 0.0 <= b <= 1.0):
            return None
        (v0, v1), (r0, r1) = self.speed_range, self.real_range
        return v0 + a * (v1 - v0), r0 + b * (r1 - r0)

    def world_point(self, speed: float, real: float) -> NDArray[np.float64]:
        """The world point of the chart at (``speed`` m/s, ``real`` 1/s): the inverse of
        ``chart_coordinates`` on the board."""
        (v0, v1), (r0, r1) = self.speed_range, self.real_range
        left, bottom, box_width, box_height = self.axes_box
        u = left + box_width * (speed - v0) / (v1 - v0)
        up = bottom + box_height * (real - r0) / (r1 - r0)
        local = np.array([(u - 0.5) * self.width, (0.5 - up) * self.height, 0.0])
        return np.asarray(self.centre, dtype=float) + self.rotation @ local


LAYOUT = BoardLayout()


def nearest_mode(result: EigenResult, speed: float, real: float) -> str:
    """The mode (weave, capsize or castering) whose eigenvalue's real part at ``speed`` is
    nearest ``real``, the sweep's four real parts interpolated linearly in speed."""
    speeds = np.asarray(result.speeds, dtype=float)
    parts = np.asarray(result.eigenvalues).real
    at_speed = np.array([np.interp(speed, speeds, parts[:, k]) for k in range(parts.shape[1])])
    distance = np.where(np.isfinite(at_speed), np.abs(at_speed - real), np.inf)
    return COLUMN_MODES[int(np.argmin(distance))]


def draw_board(result: EigenResult, layout: BoardLayout = LAYOUT) -> NDArray[np.uint8]:
    """The chart of ``result`` as an RGB image (``IMAGE_PIXELS``): the four real parts
    against speed, zero line, weave and capsize speeds marked and the self-stable band
    shaded, in ``layout``'s axes box and data limits (which ``chart_coordinates`` reads)."""
    figure = Figure(figsize=(IMAGE_PIXELS[0] / DPI, IMAGE_PIXELS[1] / DPI), dpi=DPI)
    canvas = FigureCanvasAgg(figure)
    figure.patch.set_facecolor("white")
    ax = figure.add_axes(layout.axes_box)
    speeds = np.asarray(result.speeds, dtype=float)
    real = np.asarray(result.eigenvalues).real
    stable = result.stable_range
    if stable is not None:
        high = min(stable[1], layout.speed_range[1])
        ax.axvspan(stable[0], high, color=BAND_COLOUR, alpha=0.15, lw=0,
                   label="self-stable")
    for k, (label, colour) in enumerate(zip(("weave", "weave (2nd root)", "capsize",
                                             "castering"), SERIES_COLOURS)):
        ax.plot(speeds, real[:, k], color=colour, lw=3.5, label=label)
    ax.axhline(0.0, color=ZERO_LINE_COLOUR, lw=2)
    for value, name, colour, side in ((result.weave_speed, "weave", "#000000", "right"),
                                      (result.capsize_speed, "capsize", "#8c564b", "left")):
        if value is not None and math.isfinite(value):
            ax.plot([value], [0.0], "o", color=colour, ms=12)
            ax.annotate(f"{name} speed {value:.2f} m/s", (value, 0.0),
                        xytext=(-6 if side == "right" else 6, 10), ha=side,
                        textcoords="offset points", fontsize=13, color=colour,
                        bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1})
    ax.set_xlim(*layout.speed_range)
    ax.set_ylim(*layout.real_range)
    ax.set_xlabel("speed (m/s)", fontsize=14, labelpad=1)
    ax.set_ylabel("real part (1/s)", fontsize=14, labelpad=0)
    ax.tick_params(labelsize=13)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left", fontsize=11, ncol=5, framealpha=0.9, handlelength=1.2,
              columnspacing=1.0)
    ax.set_title("Click a speed to relaunch there (and pick the nearest mode)", fontsize=15)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()


def picked_text(speed: float, mode: str, animating: bool) -> str:
    """What the page says after a click on the board."""
    then = "now animated" if animating else "press **Animate** under Mode shapes to see it"
    return f"Relaunched at **{speed:.2f} m/s**; **{mode}** mode picked ({then})."


OUTSIDE_AXES = "Click inside the chart's axes (between its speed and real-part scales)."


class EigenBoard:
    """The checkbox, the board (made at its first showing) and the click's effect.

    ``relaunch(speed)`` relaunches the bicycle (the speed box's path); ``modes`` is the
    session's ``ModeAnimation`` (its menu, speed box and ``animate``). ``eigen_ready`` and
    the callbacks run on other threads than viser's event loop: every viser write goes
    through ``write``."""

    def __init__(self, gui: viser.GuiApi, scene: viser.SceneApi, *,
                 write: Callable[[Callable[[], Any]], Any], relaunch: Callable[[float], None],
                 modes: Any, order: float | None = None,
                 layout: BoardLayout = LAYOUT) -> None:
        self.scene = scene
        self.write = write
        self.relaunch = relaunch
        self.modes = modes
        self.layout = layout
        self._lock = threading.Lock()
        self.result: EigenResult | None = None
        self.drawn: EigenResult | None = None
        self.node: viser.ImageHandle | None = None
        self.last_pick: tuple[float, str] | None = None
        """(speed, mode) of the latest click on the board."""
        self.checkbox = gui.add_checkbox(
            CHECKBOX_LABEL, False, order=order,
            hint="a copy of the eigenvalue plot beside the bicycle: click a speed on it to "
                 "relaunch there and pick the mode nearest the click")
        self.picked = gui.add_markdown("", visible=False,
                                       order=None if order is None else order + 0.01)
        self.checkbox.on_update(lambda _: self.show(bool(self.checkbox.value)))

    @property
    def shown(self) -> bool:
        """True while the checkbox asks for the board."""
        return bool(self.checkbox.value)

    def eigen_ready(self, result: EigenResult | None) -> None:
        """A new sweep (any thread): redrawn now if the board is shown, else at its next
        showing."""
        with self._lock:
            self.result = result
        if self.shown:
            self._redraw()

    def show(self, visible: bool) -> None:
        """Show the board (drawing it if the sweep changed since it was drawn) or hide it."""
        if visible:
            self._redraw()
        self.write(lambda: self._set_visible(visible))

    def _redraw(self) -> None:
        with self._lock:
            result = self.result
        if result is None or result is self.drawn:
            return
        image = DRAWER.submit(draw_board, result, self.layout).result()
        with self._lock:
            if self.result is not result:  # a newer sweep came meanwhile: it is drawn next
                return
            self.drawn = result
        self.write(lambda: self._draw(image))

    def _draw(self, image: NDArray[np.uint8]) -> None:
        """On viser's event loop: the board made (first time) or its image replaced."""
        if self.node is None:
            layout = self.layout
            self.node = self.scene.add_image(
                "/eigen_board", image, layout.width, layout.height, format="png",
                wxyz=layout.wxyz, position=layout.centre, cast_shadow=False,
                receive_shadow=False, visible=self.shown)
            self.node.on_click(self.clicked)
        else:
            self.node.image = image

    def _set_visible(self, visible: bool) -> None:
        if self.node is not None and self.node.visible != visible:
            self.node.visible = visible
        if not visible:
            self.picked.visible = False

    def clicked(self, event: viser.SceneNodePointerEvent) -> None:
        """A click on the board (viser's thread pool): ``pick`` at the clicked point."""
        point = self.layout.chart_coordinates(event.ray_origin, event.ray_direction)
        if point is None:
            self.write(lambda: self._say(OUTSIDE_AXES))
        else:
            self.pick(*point)

    def pick(self, speed: float, real: float) -> None:
        """Relaunch at ``speed`` (m/s, rounded to 0.01 and kept within the launch-speed
        slider's range) and pick the mode whose real part there is nearest ``real`` (1/s)."""
        with self._lock:
            result = self.drawn
        if result is None:
            return
        limit = LIMITS["launch_speed"]
        speed = round(min(max(speed, limit.low), limit.high), 2)
        mode = nearest_mode(result, speed, real)
        self.last_pick = (speed, mode)
        self.relaunch(speed)
        animating = bool(self.modes.animating)
        self.write(lambda: self._show_pick(speed, mode, animating))
        if animating:
            self.modes.animate(mode, speed)

    def _show_pick(self, speed: float, mode: str, animating: bool) -> None:
        self.modes.mode.value = mode
        self.modes.speed.value = speed
        self._say(picked_text(speed, mode, animating))

    def _say(self, text: str) -> None:
        self.picked.content = text
        self.picked.visible = True
