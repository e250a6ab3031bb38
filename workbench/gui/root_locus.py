"""The root locus: the eigenvalues of the linear model in the complex plane (real part across,
imaginary part up) as the speed runs through the sweep, coloured by speed, as a choice beside
the frequency plot ("Eigenvalue view"). A mode is stable where its point lies left of the
imaginary axis; the weave's pair crosses it at the weave speed, the capsize root at the
capsize speed (Meijaard, Papadopoulos, Ruina & Schwab 2007, Fig. 3 shows the same sweep as
real and imaginary parts against speed).

The eigenvalues are the library's sweep (``workbench.reduced.whipple.EigenResult``); the
drawing is matplotlib (Agg) on the side view's drawing thread (``geometry_view.DRAWER``),
made only while the root locus is the view chosen, and shown as an image.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import numpy as np
import viser
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import NDArray

from ..reduced.whipple import EigenResult
from .geometry_view import DRAWER

VIEWS = ("frequency against speed", "root locus")
SIZE_INCHES = (4.2, 3.2)
DPI = 100
REAL_RANGE = (-12.0, 6.0)
"""Real parts drawn (1/s): the castering root, far to the left, is cut off at the edge."""

CAPTION = ("*Root locus:* each point is an eigenvalue at one speed (colour). Left of the "
           "vertical line a mode dies away, right of it it grows; the weave's pair crosses "
           "it at the weave speed, the capsize root at the capsize speed.")


def root_locus_points(result: EigenResult
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(real part, imaginary part, speed) of every eigenvalue of the sweep, flattened."""
    values = np.asarray(result.eigenvalues)
    speeds = np.repeat(np.asarray(result.speeds, dtype=float)[:, None], values.shape[1], axis=1)
    keep = np.isfinite(values)
    return values.real[keep], values.imag[keep], speeds[keep]


def crossing(result: EigenResult, column: int, speed: float | None) -> complex | None:
    """The eigenvalue of ``column`` (0 weave, 2 capsize) at ``speed``, interpolated in the
    sweep (None without that speed)."""
    if speed is None or not np.isfinite(speed):
        return None
    column_values = np.asarray(result.eigenvalues)[:, column]
    speeds = np.asarray(result.speeds, dtype=float)
    return complex(np.interp(speed, speeds, column_values.real),
                   np.interp(speed, speeds, column_values.imag))


def draw_root_locus(result: EigenResult) -> NDArray[np.uint8]:
    """The root-locus drawing of ``result`` as an RGB image (H, W, 3)."""
    real, imag, speed = root_locus_points(result)
    figure = Figure(figsize=SIZE_INCHES, dpi=DPI)
    canvas = FigureCanvasAgg(figure)
    ax = figure.add_axes((0.14, 0.14, 0.68, 0.76))
    points = ax.scatter(real, imag, c=speed, s=6, cmap="viridis")
    colour_bar = figure.colorbar(points, cax=figure.add_axes((0.85, 0.14, 0.03, 0.76)))
    colour_bar.set_label("speed (m/s)", fontsize=8)
    colour_bar.ax.tick_params(labelsize=7)
    ax.axvline(0.0, color="0.3", lw=1)
    ax.axhline(0.0, color="0.7", lw=0.5)
    for column, value, name in ((0, result.weave_speed, "weave"),
                                (2, result.capsize_speed, "capsize")):
        point = crossing(result, column, value)
        if point is not None:
            ax.plot([point.real], [point.imag], "o", mfc="none", mec="tab:red", ms=8)
            ax.annotate(f"{name} {value:.2f} m/s", (point.real, point.imag), xytext=(6, 6),
                        textcoords="offset points", fontsize=8, color="tab:red",
                        bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1})
    ax.set_xlim(*REAL_RANGE)
    top = max(1.0, float(np.max(np.abs(imag), initial=0.0)) * 1.1)
    ax.set_ylim(-top, top)
    ax.set_xlabel("real part (1/s)", fontsize=8)
    ax.set_ylabel("imaginary part (rad/s)", fontsize=8)
    ax.set_title("Root locus across speed", fontsize=9)
    ax.tick_params(labelsize=7)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()


class RootLocusView:
    """The "Eigenvalue view" menu, the root-locus image and its caption; the menu shows the
    frequency plot (``frequency_handle``) or the root locus in its place. Created inside the
    plots tab right after the frequency plot; ``eigen_ready(result)`` from any thread."""

    def __init__(self, gui: viser.GuiApi, frequency_handle: Any, *,
                 write: Callable[[Callable[[], Any]], Any]) -> None:
        self.frequency_handle = frequency_handle
        self.write = write
        self._lock = threading.Lock()
        self.result: EigenResult | None = None
        self.drawn: EigenResult | None = None
        order = float(frequency_handle.order)
        self.menu = gui.add_dropdown("Eigenvalue view", VIEWS, initial_value=VIEWS[0],
                                     order=order - 0.25)
        self.image = gui.add_image(np.full((24, 42, 3), 255, dtype=np.uint8), format="png",
                                   visible=False, order=order + 0.1)
        self.caption = gui.add_markdown(CAPTION, visible=False, order=order + 0.2)
        self.menu.on_update(lambda _: self.show(self.menu.value))

    @property
    def locus_shown(self) -> bool:
        return self.menu.value == VIEWS[1]

    def eigen_ready(self, result: EigenResult | None) -> None:
        """A new sweep: redraw the root locus if it is the view shown."""
        with self._lock:
            self.result = result
        if self.locus_shown:
            self._redraw()

    def show(self, view: str) -> None:
        """Show ``view`` (one of ``VIEWS``): the frequency plot or the root locus."""
        locus = view == VIEWS[1]
        self.write(lambda: self._draw_choice(locus))
        if locus:
            self._redraw()

    def _redraw(self) -> None:
        with self._lock:
            result = self.result
        if result is None or result is self.drawn:
            return
        image = DRAWER.submit(draw_root_locus, result).result()
        with self._lock:
            self.drawn = result
        self.write(lambda: setattr(self.image, "image", image))

    def _draw_choice(self, locus: bool) -> None:
        self.frequency_handle.visible = not locus
        self.image.visible = locus
        self.caption.visible = locus
        if self.menu.value != VIEWS[int(locus)]:
            self.menu.value = VIEWS[int(locus)]
