"""What the plots show, and only where it applies: a one-line explanation under each plot, a
fixed-scale option for the roll plot (so a 0.04 deg wobble is not drawn as large as a
weave), the tyre plots only where the run rides tyres and the course plot only on the course.

Whether a run rides tyres is read from the run itself (``rides_tyres``: its rig carries a
tyre contact load), not from the scenario's name, so the user's own scenario on tyres
(``workbench.serve(scenario)``, "Your scenario") shows its tyre plots as the library's do.
"""

from __future__ import annotations

from typing import Any

import viser
from viser import uplot

from .scenario_menu import TIME_TRIAL

FIXED_ROLL_RANGE_DEG = 10.0
"""The fixed roll-and-steer scale: -10 to +10 deg."""

EXPLANATIONS = {
    "roll_steer": "Lean (roll, positive to the right) and steer angle of the bicycle. Above "
                  "the weave speed a push dies away; below it the wobble grows.",
    "eigen_plot": "Each curve is how fast a mode grows (above 0) or decays (below 0) at that "
                  "speed: the bicycle is self-stable where every curve is below 0.",
    "forces_plot": "Sideways force of the road on each tyre (slip and camber forces, "
                   "the paper's tyre model).",
    "camber_plot": "Slip angle (where the tyre points against where it rolls) and camber "
                   "(the wheel's lean) of each tyre.",
    "course_plot": "Speed, power and cadence along the course against distance.",
}
"""The line under each of the session's plots (by attribute name)."""


def rides_tyres(simulation: Any) -> bool:
    """True when the run of a ``gui.simulation.Simulation`` rides tyres (its rig has a tyre
    contact load, ``workbench.scenario.build``: contact = "tyre"), whatever its scenario is
    called."""
    run = simulation.session
    return run is not None and run.rig.tyres is not None


def run_tyres(simulation: Any) -> tuple[Any, Any] | None:
    """The (rear, front) ``TyreParameters`` the run of a ``gui.simulation.Simulation`` rides
    (its scenario's ``[contact.*]`` changes applied), or None on knife-edge wheels."""
    if not rides_tyres(simulation):
        return None
    parameters = simulation.session.rig.tyres.parameters
    return parameters["rear"], parameters["front"]


def on_course(simulation: Any) -> bool:
    """True on a time trial with a course (the course plot's distance axis)."""
    return simulation.settings.scenario == TIME_TRIAL and simulation.course is not None


def applies(plot_name: str, *, tyres: bool, course: bool) -> bool:
    """Whether a plot shows anything: the tyre plots only on a run on ``tyres``, the course
    plot only on the ``course``."""
    if plot_name in ("forces_plot", "camber_plot"):
        return tyres
    if plot_name == "course_plot":
        return course
    return True


class PlotViews:
    """Built inside the Plots tab after the plots; ``frame(simulation)`` shows and hides them
    for the run."""

    def __init__(self, gui: viser.GuiApi, plots: dict[str, Any]) -> None:
        self.plots = plots
        self.notes: dict[str, Any] = {}
        roll = plots["roll_steer"].handle
        self.fixed_scale = gui.add_checkbox(
            "Fixed roll scale", False, order=roll.order - 0.5,
            hint=f"on: roll and steer from -{FIXED_ROLL_RANGE_DEG:g} to "
                 f"+{FIXED_ROLL_RANGE_DEG:g} deg; off: the plot rescales to fit the data")
        self.fixed_scale.on_update(lambda _: self.set_fixed_scale(self.fixed_scale.value))
        for name, plot in plots.items():
            after = getattr(plot, "summary", plot.handle)  # below the eigen plot's summary
            self.notes[name] = gui.add_markdown(f"*{EXPLANATIONS[name]}*",
                                                order=after.order + 0.5)
        self.shown: tuple[bool, bool] | None = None
        """(tyres, course) the plots were last shown for."""

    def set_fixed_scale(self, fixed: bool) -> None:
        """Fix the roll plot's y range to +-``FIXED_ROLL_RANGE_DEG`` (or let it rescale).
        Assigning a handle's props is safe from viser's callback threads (it queues)."""
        handle = self.plots["roll_steer"].handle
        y = uplot.Scale(auto=False, range=(-FIXED_ROLL_RANGE_DEG, FIXED_ROLL_RANGE_DEG)) \
            if fixed else uplot.Scale(auto=True)
        handle.scales = {"x": uplot.Scale(time=False, auto=True), "y": y}

    def frame(self, simulation: Any) -> None:
        """Show only the plots that apply to the run (sent only when that changed)."""
        shown = (rides_tyres(simulation), on_course(simulation))
        if self.shown == shown:
            return
        self.shown = shown
        for name, plot in self.plots.items():
            visible = applies(name, tyres=shown[0], course=shown[1])
            for handle in (plot.handle, self.notes[name], getattr(plot, "summary", None)):
                if handle is not None and handle.visible != visible:
                    handle.visible = visible
