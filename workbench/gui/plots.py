"""Live plots (viser uPlot): sliding-window time series and the eigenvalue sweep.

Each plot keeps its own data on the server in a ring buffer of fixed length keyed by
simulated time (or distance): a sample whose key does not advance (a paused or fallen
bicycle) is not stored, and ``flush`` sends the data only when it changed, so a still
simulation streams nothing. Rewritten by reassigning the handle's ``data`` (about 0.1 ms for a
few hundred points), on viser's event loop.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Sequence

import numpy as np
import viser
import viser.uplot as uplot

from ..reduced.whipple import EigenResult

SERIES_COLOURS = ("#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf")


MAX_SAMPLES = 400
"""Ring-buffer length of every time series: 10 s at 30 Hz with room to spare (at most
400 x 3 float64 = 9.6 KiB per plot and frame)."""


class TimeSeriesPlot:
    """Values against time (or distance) over the last ``window`` seconds (or metres), at
    most ``max_samples`` of them, each at least ``min_step`` after the one before."""

    def __init__(self, gui: viser.GuiApi, title: str, labels: Sequence[str], *,
                 window: float = 10.0, unit: str = "", x_label: str = "time (s)",
                 min_step: float = 0.0, max_samples: int = MAX_SAMPLES) -> None:
        self.window = window
        self.min_step = min_step
        self.labels = tuple(labels)
        self.samples: deque[tuple[float, ...]] = deque(maxlen=max_samples)
        self.dirty = False
        self.sends = 0
        series = (uplot.Series(label=x_label),) + tuple(
            uplot.Series(label=label, stroke=SERIES_COLOURS[k % len(SERIES_COLOURS)], width=2)
            for k, label in enumerate(self.labels))
        self.handle = gui.add_uplot(
            data=tuple(np.zeros(2) for _ in range(len(self.labels) + 1)), series=series,
            title=title, scales={"x": uplot.Scale(time=False, auto=True)},
            axes=(uplot.Axis(label=x_label), uplot.Axis(label=unit)), aspect=1.6)

    def clear(self) -> None:
        """Forget every sample (after a reset)."""
        self.samples.clear()
        self.dirty = True

    def append(self, time: float, values: Sequence[float]) -> bool:
        """Add one sample and return True, unless its key does not advance past the last (time
        standing still) or by less than ``min_step``: then nothing is stored (False). Samples older
        than ``window`` before it are dropped; a key earlier than the last (a reset) starts a
        new window; the ring buffer drops the oldest beyond ``max_samples``."""
        time = float(time)
        if self.samples and time < self.samples[-1][0]:
            self.samples.clear()
        elif self.samples and (time <= self.samples[-1][0] or
                               time - self.samples[-1][0] < self.min_step - 1e-9):
            return False
        if not math.isfinite(time):
            return False
        self.samples.append((time, *(float(v) for v in values)))
        while self.samples and self.samples[0][0] < time - self.window:
            self.samples.popleft()
        self.dirty = True
        return True

    def columns(self) -> tuple[np.ndarray, ...]:
        """The data as (time, series...) arrays."""
        if len(self.samples) < 2:
            return tuple(np.zeros(2) for _ in range(len(self.labels) + 1))
        table = np.array(self.samples, dtype=float)
        return tuple(np.ascontiguousarray(table[:, k]) for k in range(table.shape[1]))

    def flush(self) -> None:
        """Send the current window to the page if it changed since the last send, in single
        precision (half the bytes of the stream: 29 KiB a frame for the three 10 s plots in
        double; float32 resolves 0.1 ms at 10 min and 1 mm at 10 km, below a pixel)."""
        if self.dirty:
            self.dirty = False
            self.sends += 1
            self.handle.data = tuple(column.astype(np.float32) for column in self.columns())


def _speed_text(v: float | None) -> str:
    return "none" if v is None else ("inf" if not math.isfinite(v) else f"{v:.2f} m/s")


def eigen_summary(result: EigenResult | None) -> str:
    """The line under the eigenvalue plot: weave and capsize speeds, self-stable range."""
    if result is None:
        return "Eigenvalues: computing..."
    stable = result.stable_range
    band = "none" if stable is None else \
        f"{_speed_text(stable[0])} to {_speed_text(stable[1])}"
    return (f"**Weave speed {_speed_text(result.weave_speed)}**, capsize speed "
            f"{_speed_text(result.capsize_speed)}; self-stable {band} (shaded)")


Y_RANGE = (-10.0, 10.0)
"""Real parts shown (1/s), as Meijaard 2007 Fig. 3."""
PLOT_PADDING = (14, 10, 0, 0)
"""Pixels around the plot (top, right, bottom, left): room for the top tick's label."""
BAND_COLOUR = "rgba(44, 160, 44, 0.15)"


def band_series(label: str, bottom: float = Y_RANGE[0]) -> uplot.Series:
    """A shaded band (``band_column``): filled down to ``bottom``, with no line."""
    return uplot.Series(label=label, stroke=BAND_COLOUR, width=0, fill=BAND_COLOUR,
                        fillTo=bottom)


def band_column(speeds: np.ndarray, stable: tuple[float, float] | None, top: float,
                bottom: float) -> tuple[np.ndarray, np.ndarray]:
    """(speeds with each band edge inside the grid repeated, band values): ``top`` on the
    self-stable range, ``bottom`` elsewhere, stepping at each edge between the two copies, so
    the filled band has vertical sides. No NaN: uPlot draws NaN as a point, not a gap."""
    speeds = np.asarray(speeds, dtype=float)
    if stable is None:
        return speeds, np.full(speeds.shape, float(bottom))
    low, high = stable
    edges = [v for v in (low, high) if speeds[0] < v < speeds[-1]]
    grid = np.sort(np.concatenate([np.unique(np.concatenate([speeds, edges])), edges]))
    band = np.where((grid > low) & (grid < high), float(top), float(bottom))
    for edge, inside_after in zip((low, high), (True, False)):
        k = np.flatnonzero(grid == edge)
        if len(k) == 2:
            band[k[1 if inside_after else 0]] = top
        elif len(k) == 1 and low <= grid[k[0]] <= high:
            band[k[0]] = top
    return grid, band


DRAWN_STRIDE = 2
"""The plot draws every second speed of the sweep (0.1 m/s of the 0.05 m/s grid; the curves
are smooth at that scale, the marker speeds and the band's edges are inserted exactly), which
halves every resend of its columns."""

SPEED_MARKER_STEP = 0.2
"""m/s the current speed must move before the eigenvalue plot's marker is redrawn (2 % of the
plot's 0-10 m/s; the readout shows the speed itself)."""


class EigenPlot:
    """Real parts of the eigenvalues against speed, with weave, capsize and current speeds
    marked as points on the zero line (Meijaard 2007, Fig. 3), the self-stable band shaded,
    and in the tyre scenarios the tyre plant's weave and capsize (``set_tyre``)."""

    LABELS = ("weave", "weave (2nd root)", "capsize", "castering", "weave speed",
              "capsize speed", "current speed", "self-stable", "tyre weave", "tyre capsize")

    def __init__(self, gui: viser.GuiApi) -> None:
        self.result: EigenResult | None = None
        self.tyre: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self.last_sent: tuple[np.ndarray, ...] = ()
        self.speed = 0.0
        self.pinned: EigenResult | None = None
        lines = tuple(uplot.Series(label=label, stroke=colour, width=2)
                      for label, colour in zip(self.LABELS[:4], SERIES_COLOURS))
        markers = tuple(
            uplot.Series(label=label, stroke=colour, width=0, auto=False, spanGaps=False,
                         points=uplot.Series_Points(show=True, size=11, fill=colour))
            for label, colour in zip(self.LABELS[4:7], ("#000000", "#8c564b", "#e377c2")))
        tyre = tuple(uplot.Series(label=label, stroke=colour, width=2, dash=(6.0, 4.0))
                     for label, colour in zip(self.LABELS[8:], ("#d62728", "#2ca02c")))
        self.series = (uplot.Series(label="v (m/s)"),) + lines + markers \
            + (band_series(self.LABELS[7]),) + tyre
        self.handle = gui.add_uplot(
            data=tuple(np.zeros(2) for _ in range(len(self.series))), series=self.series,
            title="Eigenvalues: real parts (growth rate) against speed",
            scales={"x": uplot.Scale(time=False, auto=True),
                    "y": uplot.Scale(auto=False, range=Y_RANGE)},
            axes=(uplot.Axis(label="speed (m/s)"), uplot.Axis(label="Re (1/s)")),
            legend=uplot.Legend(show=True, live=False), padding=PLOT_PADDING, aspect=1.3)
        self.summary = gui.add_markdown(eigen_summary(None))

    def columns(self) -> tuple[np.ndarray, ...]:
        """(speed, four real-part series, three marker series, the self-stable band, the
        tyre plant's weave and capsize) with the marker speeds and band edges inserted into
        the speed grid; markers are NaN away from their own speed, the band NaN outside."""
        result = self.result
        if result is None:
            return tuple(np.zeros(2) for _ in range(len(self.handle.series)))
        marks = [result.weave_speed, result.capsize_speed, self.speed]
        extra = [v for v in marks if v is not None and math.isfinite(v)]
        grid = np.append(result.speeds[::DRAWN_STRIDE], result.speeds[-1])
        speeds, band = band_column(np.unique(np.concatenate([grid, extra])),
                                   result.stable_range, Y_RANGE[1], Y_RANGE[0])
        real = result.eigenvalues.real
        lines = [np.interp(speeds, result.speeds, real[:, k]) for k in range(4)]
        markers = []
        for v in marks:
            column = np.full(speeds.shape, np.nan)
            if v is not None and math.isfinite(v):
                column[np.argmin(np.abs(speeds - v))] = 0.0
            markers.append(column)
        tyre = [np.full(speeds.shape, np.nan), np.full(speeds.shape, np.nan)]
        if self.tyre is not None:
            tyre_speeds, weave, capsize = self.tyre
            inside = (speeds >= tyre_speeds[0]) & (speeds <= tyre_speeds[-1])
            for column, values in zip(tyre, (weave, capsize)):
                column[inside] = np.interp(speeds[inside], tyre_speeds, values)
        pinned = [] if self.pinned is None else [
            np.interp(speeds, self.pinned.speeds, self.pinned.eigenvalues.real[:, k])
            for k in range(4)]
        return (speeds, *lines, *markers, band, *tyre, *pinned)

    def set_pinned(self, result: EigenResult | None) -> None:
        """Add a pinned design's four real-part curves, dashed and lighter, as extra series
        after the tyre plant's (``workbench.gui.pin``); None removes them."""
        self.pinned = result
        extra = () if result is None else tuple(
            uplot.Series(label=f"pinned {label}", stroke=colour, width=1.5, dash=(6.0, 4.0),
                         alpha=0.55)
            for label, colour in zip(self.LABELS[:4], SERIES_COLOURS))
        self.handle.series = self.series + extra
        self.flush()

    def set_result(self, result: EigenResult) -> None:
        """Show a new eigenvalue sweep (the tyre plant's curves go until ``set_tyre``)."""
        self.result = result
        self.tyre = None
        self.flush()

    def set_tyre(self, speeds: np.ndarray, weave: np.ndarray, capsize: np.ndarray) -> None:
        """Show the tyre plant's weave and capsize real parts (1/s) at ``speeds`` (m/s)."""
        self.tyre = (np.asarray(speeds, dtype=float), np.asarray(weave, dtype=float),
                     np.asarray(capsize, dtype=float))
        self.flush()

    def set_speed(self, speed: float) -> None:
        """Move the current-speed marker, sent when it moved by more than
        ``SPEED_MARKER_STEP``: each move resends the plot's every column (about 18 KiB for
        205 speeds; uPlot has no update of one series), which a changing speed did every
        0.05 m/s."""
        if abs(speed - self.speed) > SPEED_MARKER_STEP:
            self.speed = speed
            self.flush()

    def flush(self) -> None:
        """Send the data (in single precision, as ``TimeSeriesPlot.flush``) and the summary
        line to the page."""
        self.last_sent = self.columns()
        self.summary.content = eigen_summary(self.result)
        self.handle.data = tuple(column.astype(np.float32) for column in self.last_sent)
