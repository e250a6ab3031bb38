"""The rest of the eigenvalue view: imaginary parts, what the speeds mean, relaunching there,
and the tyre plant's eigenvalues in the tyre scenarios.

- ``FrequencyPlot``: |Im(s)| / 2 pi (Hz) of each mode against speed, with the self-stable band
  shaded (Meijaard 2007 Fig. 3 plots real and imaginary parts together; here they are two
  plots sharing the speed axis), and the tyre plant's weave frequency when it is known.
- ``speed_meanings``: the weave and capsize speeds in words, including what "none" means.
- A speed box with "Relaunch at this speed": viser does not report clicks on a uPlot, so the
  speed is typed rather than clicked; the button posts ``SetValue("launch_speed", v)``, as
  the launch-speed slider does. The clickable chart in the scene
  (``workbench.gui.eigen_board``) relaunches through the same ``relaunch_at``.
- ``tyre_sweep``: the tyre plant linearised at ``TYRE_SPEEDS`` (``workbench.linearisation
  .tyre_stability``: about 2 s for a road bicycle), run by an ``EigenWorker`` of its own so it
  never holds up the simulation, the page or the knife-edge sweep.
"""

from __future__ import annotations

import math
import concurrent.futures
import multiprocessing
import threading
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import viser
import viser.uplot as uplot

from ..components.tyre import TyreParameters
from ..linearisation.tyre_stability import TyreStability, tyre_stability
from ..model.files import Model
from ..reduced.whipple import EigenResult
from .events import EventQueue, SetValue
from .plots import PLOT_PADDING, SERIES_COLOURS, band_column, band_series
from .slider_limits import LIMITS

TYRE_SPEEDS = np.linspace(0.5, 10.0, 20)
"""Speeds (m/s) at which the tyre plant is linearised (20 speeds: about 2 s of CPU)."""
FREQUENCY_TOP_HZ = 2.0
"""Top of the frequency plot (Hz): the benchmark's weave reaches 1.6 Hz at 10 m/s."""


SWEEPS_PER_PROCESS = 4
"""Tyre sweeps one worker process runs before a fresh one replaces it. Every tyre plant a
sweep builds leaves memory behind in DART (about 9 MB a sweep, measured by
``tests/gui/test_gui_session_memory.py``), so the sweeps run in a worker process that is
recycled, never in the server, whose memory must stay flat as tabs come and go (issue 13)."""

_sweep_lock = threading.Lock()
_sweep_pool: ProcessPoolExecutor | None = None


def tyre_sweep(model: Model, tyres: tuple[TyreParameters, TyreParameters]
               ) -> concurrent.futures.Future[TyreStability]:
    """The tyre plant's weave and capsize at ``TYRE_SPEEDS`` on (rear, front) ``tyres`` (the
    run's own, its scenario's tyre changes included) beside the knife-edge model's, ordered
    from the shared sweep process (see ``SWEEPS_PER_PROCESS``): a future, which the tab's
    ``EigenWorker`` waits for, or cancels when the tab closes or a newer sweep replaces it
    (every tab's sweeps share the one process, 2 s each: waited for to the end, a closed
    tab's queued sweeps kept its session alive behind them)."""
    global _sweep_pool
    with _sweep_lock:
        if _sweep_pool is None:
            _sweep_pool = ProcessPoolExecutor(
                1, mp_context=multiprocessing.get_context("spawn"),
                max_tasks_per_child=SWEEPS_PER_PROCESS)
        return _sweep_pool.submit(tyre_stability, model, TYRE_SPEEDS, tyres=tyres)


def _speed(v: float | None) -> str:
    return "none" if v is None else f"{v:.2f} m/s"


def speed_meanings(result: EigenResult | None, tyre: TyreStability | None = None) -> str:
    """What the weave and capsize speeds (and the self-stable band) mean, in words; a speed
    that does not exist on the plot's range says why."""
    if result is None:
        return ""
    top = float(result.speeds[-1])
    weave_real = np.where(result.modes[:, 0] == "weave", result.eigenvalues[:, 0].real, np.nan)
    lines = []
    if result.weave_speed is not None:
        lines.append(f"**Weave speed {_speed(result.weave_speed)}**: below it the weave (a "
                     "roll-and-steer wobble) grows; above it the weave dies away.")
    elif np.all(np.isnan(weave_real)):
        lines.append(f"**Weave speed none**: this bicycle has no weave (no oscillating mode) "
                     f"from 0 to {top:.0f} m/s.")
    elif np.nanmax(weave_real) < 0:
        lines.append(f"**Weave speed none**: the weave dies away at every speed it exists "
                     f"on 0-{top:.0f} m/s, so there is no speed where it starts to grow.")
    else:
        lines.append(f"**Weave speed none**: the weave grows at every speed up to "
                     f"{top:.0f} m/s: its real part never falls below zero.")
    capsize_real = np.where(result.modes[:, 2] == "capsize", result.eigenvalues[:, 2].real,
                            np.nan)
    if result.capsize_speed is not None:
        lines.append(f"**Capsize speed {_speed(result.capsize_speed)}**: above it the "
                     "capsize mode (a slow, non-oscillating lean) grows: the bicycle slowly "
                     "falls over, which any rider corrects easily.")
    elif np.any(capsize_real > 0):
        lines.append("**Capsize speed none**: the capsize mode (a slow lean) grows wherever "
                     f"it exists on 0-{top:.0f} m/s, so there is no speed where it turns "
                     "unstable.")
    else:
        lines.append("**Capsize speed none**: the capsize mode does not turn unstable on "
                     f"0-{top:.0f} m/s.")
    stable = result.stable_range
    if stable is None:
        lines.append("**Never self-stable** here: some real part is above zero at every "
                     "speed.")
    else:
        high = "every higher speed" if not math.isfinite(stable[1]) else f"{stable[1]:.2f} m/s"
        lines.append(f"**Self-stable** (shaded) from {stable[0]:.2f} m/s to {high}: every "
                     "real part is below zero, so every small motion dies away by itself.")
    if tyre is not None:
        lines.append(f"On its tyres (dashed): weave speed {_speed(tyre.tyre_weave_speed)}, "
                     f"capsize speed {_speed(tyre.tyre_capsize_speed)} (knife edge "
                     f"{_speed(tyre.rolling_weave_speed)}, "
                     f"{_speed(tyre.rolling_capsize_speed)}).")
    return "\n\n".join(lines)


class FrequencyPlot:
    """Imaginary parts as frequencies (Hz) of the four eigenvalues against speed, the
    self-stable band shaded, and the tyre plant's weave frequency (``set_tyre``)."""

    LABELS = ("weave", "weave (2nd root)", "capsize", "castering", "self-stable",
              "tyre weave")

    def __init__(self, gui: viser.GuiApi) -> None:
        self.result: EigenResult | None = None
        self.tyre: TyreStability | None = None
        self.last_sent: tuple[np.ndarray, ...] = ()
        lines = tuple(uplot.Series(label=label, stroke=colour, width=2)
                      for label, colour in zip(self.LABELS[:4], SERIES_COLOURS))
        band = band_series(self.LABELS[4], bottom=0.0)
        tyre = uplot.Series(label=self.LABELS[5], stroke=SERIES_COLOURS[0], width=2,
                            dash=(6.0, 4.0))
        self.handle = gui.add_uplot(
            data=tuple(np.zeros(2) for _ in range(len(self.LABELS) + 1)),
            series=(uplot.Series(label="v (m/s)"), *lines, band, tyre),
            title="Eigenvalues: imaginary parts as frequency against speed",
            scales={"x": uplot.Scale(time=False, auto=True),
                    "y": uplot.Scale(auto=False, range=(0.0, FREQUENCY_TOP_HZ))},
            axes=(uplot.Axis(label="speed (m/s)"), uplot.Axis(label="|Im| / 2 pi (Hz)")),
            legend=uplot.Legend(show=True, live=False), padding=PLOT_PADDING, aspect=1.6)

    def columns(self) -> tuple[np.ndarray, ...]:
        """(speed, four frequency series in Hz, the band, the tyre weave frequency)."""
        result = self.result
        if result is None:
            return tuple(np.zeros(2) for _ in range(len(self.LABELS) + 1))
        speeds, band = band_column(result.speeds, result.stable_range, FREQUENCY_TOP_HZ, 0.0)
        frequencies = [np.interp(speeds, result.speeds,
                                 np.abs(result.eigenvalues[:, k].imag) / (2 * math.pi))
                       for k in range(4)]
        tyre = np.full(speeds.shape, np.nan)
        if self.tyre is not None:
            inside = (speeds >= TYRE_SPEEDS[0]) & (speeds <= TYRE_SPEEDS[-1])
            tyre[inside] = np.interp(speeds[inside], self.tyre.speeds,
                                     np.abs(self.tyre.tyre_weave.imag) / (2 * math.pi))
        return (speeds, *frequencies, band, tyre)

    def flush(self) -> None:
        """Send the data to the page."""
        self.last_sent = self.columns()
        self.handle.data = self.last_sent


class EigenPanel:
    """Under the real-part plot: the meanings, the frequency plot and the relaunch box."""

    def __init__(self, gui: viser.GuiApi, events: EventQueue) -> None:
        self.events = events
        self.meanings = gui.add_markdown("")
        self.frequency = FrequencyPlot(gui)
        limit = LIMITS["launch_speed"]
        self.relaunch_speed = gui.add_number("Relaunch speed (m/s)", 5.0, min=limit.low,
                                             max=limit.high, step=0.1,
                                             hint="type a speed from the plot (viser does "
                                                  "not report clicks on a plot)")
        self.relaunch = gui.add_button("Relaunch at this speed")
        self.relaunch.on_click(lambda _: self.relaunch_at_typed_speed())

    def relaunch_at_typed_speed(self) -> None:
        """Relaunch at the speed in the box (as the launch-speed slider would)."""
        self.relaunch_at(float(self.relaunch_speed.value))

    def relaunch_at(self, speed: float) -> None:
        """Relaunch at ``speed`` (m/s): the box's path, also the scene chart's click's."""
        self.events.post(SetValue("launch_speed", float(speed)))

    def set_result(self, result: EigenResult) -> None:
        """A new knife-edge sweep (on viser's event loop): the tyre curves go until the tyre
        plant's own arrive."""
        self.frequency.result, self.frequency.tyre = result, None
        self.frequency.flush()
        self.meanings.content = speed_meanings(result)

    def set_tyre(self, tyre: TyreStability) -> None:
        """The tyre plant's sweep of the same model (on viser's event loop)."""
        self.frequency.tyre = tyre
        self.frequency.flush()
        self.meanings.content = speed_meanings(self.frequency.result, tyre)
