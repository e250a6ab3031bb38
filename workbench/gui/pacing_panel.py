"""The time trial's pacing on the page: a "Pacing" folder (constant power or the optimal plan,
the rider's critical power and W') and the W' balance plot against distance, ridden and
planned. Callbacks only post ``SetPacing`` events (``workbench.gui.pacing_ride``); drawing
runs on viser's event loop with the rest of the frame.
"""

from __future__ import annotations

import math
from typing import Any

import viser

from .events import EventQueue
from .pacing_ride import PACING_CHOICES, PACING_LIMITS, PacedSimulation, SetPacing
from .plots import TimeSeriesPlot
from .scenario_menu import TIME_TRIAL
from .simulation import Simulation

WPRIME_PLOT_STEP = 10.0
"""Metres between samples of the W' plot (400 samples for the 4 km course)."""


class PacingControls:
    """The "Pacing (time trial)" folder; enabled only on a time trial of a ``PacedSimulation``."""

    def __init__(self, gui: viser.GuiApi, events: EventQueue, simulation: Simulation) -> None:
        self.events = events
        self._writing = False
        pacing = simulation.pacing if isinstance(simulation, PacedSimulation) else None
        with gui.add_folder("Pacing (time trial)"):
            self.choice = gui.add_dropdown(
                "Pacing", PACING_CHOICES,
                initial_value=pacing.pacing if pacing else PACING_CHOICES[0])
            self.sliders: dict[str, Any] = {}
            for name, limit in PACING_LIMITS.items():
                value = getattr(pacing, name) if pacing else limit.low
                self.sliders[name] = gui.add_slider(
                    limit.label, min=limit.low, max=limit.high, step=limit.step,
                    initial_value=value)
        self.choice.on_update(lambda _: self._post("pacing", self.choice.value))
        for name, slider in self.sliders.items():
            slider.on_update(lambda _, n=name, s=slider: self._post(n, s.value))
        self.show(simulation)

    def _post(self, name: str, value: Any) -> None:
        if not self._writing:
            self.events.post(SetPacing(name, value))

    def show(self, simulation: Simulation) -> None:
        """Enable the folder on a time trial and write back the simulation's values."""
        paced = isinstance(simulation, PacedSimulation) and \
            simulation.settings.scenario == TIME_TRIAL and simulation.course is not None
        self._writing = True
        try:
            for handle in (self.choice, *self.sliders.values()):
                handle.disabled = not paced
            if isinstance(simulation, PacedSimulation):
                pacing = simulation.pacing
                if self.choice.value != pacing.pacing:
                    self.choice.value = pacing.pacing
                for name, slider in self.sliders.items():
                    value = float(getattr(pacing, name))
                    if not math.isclose(slider.value, value, abs_tol=1e-9):
                        slider.value = value
        finally:
            self._writing = False


class WPrimePlot:
    """W' balance (kJ) against distance: as ridden, and as planned when there is a plan."""

    def __init__(self, gui: viser.GuiApi) -> None:
        self.plot = TimeSeriesPlot(gui, "W' balance (kJ) on the course",
                                   ("ridden", "plan (0 until there is one)"),
                                   window=1e6, x_label="distance (m)", unit="kJ",
                                   min_step=WPRIME_PLOT_STEP)

    def append(self, simulation: Simulation, distance: float) -> TimeSeriesPlot | None:
        """Add the current sample; the plot to flush, or None off a paced time trial."""
        if not (isinstance(simulation, PacedSimulation) and simulation.paced):
            return None
        planned = simulation.plan_wprime_at(distance)
        self.plot.append(distance, (simulation.meter.balance / 1000.0,
                                    planned / 1000.0 if math.isfinite(planned) else 0.0))
        return self.plot

