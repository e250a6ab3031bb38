"""One visitor's workbench: a simulation with its own loop thread, eigen worker, scene, panel
and plots, drawn into one browser tab (a ``viser.ClientHandle``) or, in presenter mode, into
every tab (the ``viser.ViserServer``).

Threads: viser's (browser callbacks, which only post events to this session's queue), the
session's simulation loop (steps the plant, applies events, publishes) and its eigen worker.
Every write to the scene or the panel after construction runs on viser's event loop through
``LoopWriter``; construction itself must run there too (``SessionManager`` builds sessions in
an async connect callback) or before any tab is connected (presenter mode).
"""

from __future__ import annotations

import math
import threading
import time
from typing import Callable

import numpy as np
import viser

from ..core.paths import STATIC_DIR
from ..linearisation.tyre_stability import TyreStability
from ..model.files import Model
from ..reduced.whipple import EigenResult
from .controls import Controls
from .eigen_board import EigenBoard
from .eigen_panel import EigenPanel, tyre_sweep
from .eigen_worker import EigenWorker
from .events import EventQueue
from .lessons_tab import LessonsTab
from .loop import LoopStats, SimulationLoop
from .loop_writer import LoopWriter
from .mode_animation import ModeAnimation
from .model_menu import ModelMenu
from .pacing_panel import PacingControls, WPrimePlot
from .plot_views import PlotViews, on_course, run_tyres
from .plots import EigenPlot, TimeSeriesPlot
from .road_view import RoadView
from .root_locus import RootLocusView
from .scenario_menu import TIME_TRIAL
from .scene import Scene
from .simulation import Simulation
from .snapshot import Snapshot, format_duration
from .views import Views

TITLE = "Cycling dynamics workbench"

READOUT_PERIOD = 0.2
"""Seconds between readout-table and status-line updates (text people read, not animation)."""

ERROR_SECONDS = 8.0
"""How long a refused value's message stays in the status line."""

BEHIND_SHARE = 0.9
"""Below this share of the requested speed the status line says the machine cannot keep up."""

COURSE_PLOT_STEP = 10.0
"""Metres between samples of the on-the-course plot (400 samples for the 4 km course)."""


def help_markdown() -> str:
    """The help text shown at the top of the panel (``static/help.md``)."""
    path = STATIC_DIR / "help.md"
    return path.read_text(encoding="utf-8") if path.is_file() else f"### {TITLE}"


class Session:
    """A running session (see the module docstring): ``start()``, ``stop()``.

    ``load_note()`` describes what shares the machine (``"3 sessions on 2 cores"``), shown
    when the simulation falls behind real time."""

    def __init__(self, target: viser.ViserServer | viser.ClientHandle, simulation: Simulation,
                 *, write: LoopWriter, publish_rate: float = 30.0, speed_factor: float = 1.0,
                 paused: bool = False, load_note: Callable[[], str] = lambda: "",
                 defer_plots: bool = False,
                 on_built: Callable[[Session], None] = lambda session: None) -> None:
        self.target = target
        self.on_built = on_built
        self._options = (publish_rate, speed_factor, paused)
        self.built = False
        self.write = write
        self.load_note = load_note
        self._lock = threading.Lock()
        self._scene_model: Model | None = None
        self._pending_model: Model | None = None
        self._settings_stale = False
        self.closing = False
        self.errors: list[str] = []
        self._error_until = 0.0
        self._next_readout = 0.0
        self.eigen_result: EigenResult | None = None
        self.eigen_model: Model | None = None
        self.linear_model: Model | None = None
        """A bicycle the eigenvalue view shows instead of the plant's (a lesson's
        two-mass-skate bicycle, which the 3D plant cannot roll), or None."""
        self.events = EventQueue()
        self.simulation = simulation
        gui = target.gui
        self.controls = Controls(gui, self.events, simulation.settings,
                                 scenarios=simulation.scenarios,
                                 live_fields=simulation.live_fields, speed_factor=speed_factor,
                                 paused=paused, write=write)
        self.controls.follow.on_update(lambda _: self._set_follow(self.controls.follow.value))
        self.model_menu = ModelMenu(gui, startup=simulation.base_model, events=self.events,
                                    show_linear=self.show_linear_model,
                                    on_error=self._show_error,
                                    order=self.controls.scenario.order + 0.1)
        self.pacing = PacingControls(gui, self.events, simulation)
        gui.main_panel.dock_right()
        self.scene = Scene(target)
        self.road_view = RoadView(target.scene)
        self._draw_model(simulation.model)
        if not defer_plots:
            self.build_plots()

    def build_plots(self) -> None:
        """The rest of the page, after the panel and the bicycle (which ``__init__`` sends
        first, so that a tab can draw them before the plots, the hidden tabs and the course
        arrive): the plots panel and its tabs, the views, the course, the eigen workers and
        the loop; then ``on_built(self)``. ``__init__`` calls it unless ``defer_plots``; then
        the caller does, once, before ``start()``."""
        gui, simulation, write = self.target.gui, self.simulation, self.write
        publish_rate, speed_factor, paused = self._options
        self.plots_panel = gui.add_panel()
        with self.plots_panel.add_tab("Plots"):
            self.roll_steer = TimeSeriesPlot(gui, "Roll and steer (deg)", ("roll", "steer"),
                                             unit="deg")
            self.eigen_plot = EigenPlot(gui)
            self.eigen_panel = EigenPanel(gui, self.events)
            self.root_locus = RootLocusView(gui, self.eigen_panel.frequency.handle, write=write)
            self.modes = ModeAnimation(gui, scene=self.scene, events=self.events, write=write,
                                       model=lambda: self.linear_model or self.simulation.model,
                                       resume_paused=lambda: self.controls.paused)
            self.eigen_board = EigenBoard(gui, self.target.scene, write=write,
                                          relaunch=self.eigen_panel.relaunch_at,
                                          modes=self.modes,
                                          order=self.eigen_panel.relaunch.order + 0.05)
            self.forces_plot = TimeSeriesPlot(gui, "Lateral tyre force (N)",
                                              ("front", "rear"), unit="N")
            self.camber_plot = TimeSeriesPlot(
                gui, "Slip and camber angles (deg)",
                ("front slip", "rear slip", "front camber", "rear camber"), unit="deg")
            self.course_plot = TimeSeriesPlot(
                gui, "On the course: speed, power, cadence",
                ("speed (km/h)", "power (W / 10)", "cadence (rpm)"), window=1e6,
                x_label="distance (m)", min_step=COURSE_PLOT_STEP)
            self.wprime_plot = WPrimePlot(gui)
            self.plot_views = PlotViews(gui, {name: getattr(self, name) for name in (
                "roll_steer", "eigen_plot", "forces_plot", "camber_plot", "course_plot")})
        with self.plots_panel.add_tab("Lessons"):
            self.lessons = LessonsTab(gui, events=self.events, write=write,
                                      show_model=self.show_linear_model)
        with self.plots_panel.add_tab("Help"):
            self.help = gui.add_markdown(help_markdown())
        self.plots_panel.dock_left()
        self.plots_panel.set_width(440)
        self.eigen_worker = EigenWorker(self._eigen_ready, self._eigen_failed)
        self.tyre_worker = EigenWorker(self._tyre_ready, self._eigen_failed, compute=tyre_sweep)
        simulation.on_model_change = self._model_changed
        self.loop = SimulationLoop(simulation, self.events, publish=self._publish,
                                   on_error=self._show_error, publish_rate=publish_rate,
                                   speed_factor=speed_factor, paused=paused)
        self.views = Views(self, on_error=self._show_error)
        self._model_changed(simulation.model)
        self.built = True
        self.on_built(self)

    # -- life cycle -----------------------------------------------------------------------
    def start(self) -> "Session":
        """Start the simulation loop (the plots built: see ``build_plots``)."""
        self.loop.start()
        return self

    def stop(self) -> None:
        """Stop the loop and the eigen workers (the tab's handles go with its connection);
        nothing runs yet before ``build_plots``."""
        self.closing = True
        if not self.built:
            return
        self.modes.stop()
        self.loop.stop()
        self.eigen_worker.stop()
        self.tyre_worker.stop()

    def show_linear_model(self, model: Model | None) -> None:
        """Show ``model``'s eigenvalues instead of the plant's from now on (None: the plant's
        again), whatever the simulation resets or rebuilds meanwhile."""
        self.linear_model = model
        self.eigen_worker.submit(model or self.simulation.model)

    # -- callbacks from the other threads -------------------------------------------------
    def _model_changed(self, model: Model) -> None:
        """On the simulation thread: a new model (geometry or reset). Recompute eigenvalues
        off-thread (the tyre plant's too when the run rides tyres) and redraw the bodies at
        the next publish."""
        linear = self.linear_model
        self.eigen_worker.submit(linear or model)
        tyres = run_tyres(self.simulation)  # the scenario's tyre changes included
        if linear is None and tyres is not None:
            self.tyre_worker.submit(model, tyres)
        with self._lock:
            self._pending_model = model

    def _eigen_ready(self, model: Model, result: EigenResult) -> None:
        self.eigen_result, self.eigen_model = result, model
        self.views.eigen_ready(model)
        self.eigen_board.eigen_ready(result)
        self.write(lambda: self._draw_eigenvalues(result))

    def _draw_eigenvalues(self, result: EigenResult) -> None:
        if self.closing:
            return
        with self.target.atomic():
            self.eigen_plot.set_result(result)
            self.eigen_panel.set_result(result)

    def _tyre_ready(self, model: Model, tyre: TyreStability) -> None:
        if model is self.eigen_model:
            self.write(lambda: self._draw_tyre_eigenvalues(tyre))

    def _draw_tyre_eigenvalues(self, tyre: TyreStability) -> None:
        if self.closing:
            return
        with self.target.atomic():
            self.eigen_plot.set_tyre(tyre.speeds, tyre.tyre_weave.real, tyre.tyre_capsize)
            self.eigen_panel.set_tyre(tyre)

    def _eigen_failed(self, message: str) -> None:
        self._show_error(message)

    def _show_error(self, message: str) -> None:
        """A refused value or rebuild: shown in the status line, and the controls are set
        back to the settings the simulation kept at the next frame."""
        self.errors.append(message)
        del self.errors[:-20]
        self._error_until = time.monotonic() + ERROR_SECONDS
        self._settings_stale = True

    def _set_follow(self, follow: bool) -> None:
        self.write(lambda: self._draw_follow(follow))

    def _draw_follow(self, follow: bool) -> None:
        self.scene.follow = follow
        if not follow:
            self.scene.root.position = (0.0, 0.0, 0.0)

    def _draw_model(self, model: Model) -> None:
        if model is not self._scene_model:
            self.scene.set_model(model, self.simulation.bodies)
            self._scene_model = model

    def _publish(self, snapshot: Snapshot, stats: LoopStats) -> None:
        """On the simulation thread, when the loop publishes: draw on the event loop."""
        self.write(lambda: self._draw_frame(snapshot, stats))

    def _draw_frame(self, snapshot: Snapshot, stats: LoopStats) -> None:
        """On viser's event loop: scene, plots (only what changed) and readouts; nothing
        once the session is closing (its tab may be gone)."""
        if self.closing:
            return
        with self._lock:
            pending, self._pending_model = self._pending_model, None
        stale, self._settings_stale = self._settings_stale, False
        with self.target.atomic():
            if pending is not None:
                self._draw_model(self.simulation.model)
            if pending is not None or stale:
                self.controls.show_settings(self.simulation.settings,
                                            self.simulation.live_fields)
                self.pacing.show(self.simulation)
            self.model_menu.show(self.linear_model or self.simulation.base_model)
            self.scene.show_course(self.simulation.course if on_course(self.simulation)
                                   else None)
            self.scene.update(snapshot)
            self.road_view.frame(self.simulation)
            self.views.frame(snapshot)
            self.plot_views.frame(self.simulation)
            self.roll_steer.append(snapshot.time, (math.degrees(snapshot.roll),
                                                   math.degrees(snapshot.steer)))
            self.forces_plot.append(snapshot.time, snapshot.lateral_force)
            self.camber_plot.append(snapshot.time, np.degrees(snapshot.slip + snapshot.camber))
            plots = [self.roll_steer, self.forces_plot, self.camber_plot]
            rider = self.simulation.rider
            if self.simulation.course is not None and \
                    self.simulation.settings.scenario == TIME_TRIAL and rider is not None:
                self.course_plot.append(snapshot.distance, (
                    snapshot.speed * 3.6, rider.power.last_power / 10.0, snapshot.cadence_rpm))
                plots += [self.course_plot, self.wprime_plot.append(self.simulation,
                                                                    snapshot.distance)]
            for plot in filter(None, plots):
                plot.flush()
            if snapshot.status == "running":  # a capsize's speed must not drag the marker
                self.eigen_plot.set_speed(snapshot.speed)
            now = time.monotonic()
            if now >= self._next_readout or snapshot.status != "running":
                self._next_readout = now + READOUT_PERIOD
                self.controls.show_readouts(snapshot, stats.simulation_rate, stats.frame_rate,
                                            behind=self._behind(snapshot, stats))
                self._show_state(snapshot, stats)

    def _behind(self, snapshot: Snapshot, stats: LoopStats) -> str:
        """Why the ride is slower than asked, or "" when it keeps up (or stands still)."""
        if stats.paused or snapshot.status != "running" or \
                stats.simulation_rate >= BEHIND_SHARE * stats.speed_factor:
            return ""
        note = self.load_note()
        return (f"behind real time: the machine keeps up with {stats.simulation_rate:.2f} s "
                f"per second{f' ({note})' if note else ''}; the ride slows evenly")

    def _show_state(self, snapshot: Snapshot, stats: LoopStats) -> None:
        """The status line: running, paused or fallen, and a refused value for a while."""
        if snapshot.status == "finished":
            ridden = "the course" if self.simulation.settings.scenario == TIME_TRIAL else \
                "the run"
            line = (f"**Finished** {ridden} in {format_duration(snapshot.time)}. "
                    "Press **Reset** to ride it again.")
        elif snapshot.status != "running":
            what = "fallen" if snapshot.status == "fallen" else "diverged"
            when = snapshot.stop_time if math.isfinite(snapshot.stop_time) else snapshot.time
            because = f" ({snapshot.reason})" if snapshot.reason else ""
            line = (f"**The bicycle has {what}** at t = {when:.2f} s{because}. "
                    "Press **Reset**.")
        else:
            state = "Paused" if stats.paused else (
                f"Running{' in slow motion' if stats.speed_factor < 1 else ''}")
            pushing = " (pushing)" if snapshot.pushing else ""
            line = f"**{state}**{pushing}: {self.simulation.settings.scenario}"
        if time.monotonic() < self._error_until and self.errors:
            line += f"\n\n**Refused:** {self.errors[-1]}"
        self.controls.show_status(line)
