"""``workbench.serve(x)``: the live browser view of your own model, plant or scenario.

As MuJoCo's ``launch_passive``: a script builds what it wants to see, hands it over and gets
the running viser workbench (``workbench.gui.app.Workbench``) back. ``x`` may be

- a model name or ``.toml`` path, or a ``workbench.model.files.Model`` (an edited one, e.g.
  ``adjust_geometry(model, trail=0.1)``): the workbench's scenarios ride that model;
- a plant (``workbench.build_plant(...)``, with the loads you added): the first run of the
  scenario is that plant, loads included (the workbench then launches it at its launch speed
  and roll rate, as it does every plant); a restart or a changed slider builds a new plant of
  the same model;
- a ``workbench.Scenario`` (``Scenario.from_toml(path)``): the menu gets "Your scenario",
  selected at the start, which runs that scenario through the one run loop
  (``workbench.scenario``) as ``workbench.run(scenario)`` does: its road drawn, its pushes
  (with their arrows), contact, power, wind and controllers; Reset re-runs it and the
  sliders edit it (``workbench.gui.scenario_choice``). One the page cannot run is a
  ModelError naming the field.

``serve`` prints the URL and, with ``block=True`` (the default), serves until ``seconds`` have
passed or Ctrl-C; with ``block=False`` it returns at once and the caller calls ``stop()``.
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from ..core.errors import ModelError
from ..model.files import Model
from ..plant import build_plant
from ..scenario.scenario import Scenario
from .app import Workbench, WorkbenchOptions
from .binding import DEFAULT_HOST
from .scenario_menu import SELF_STABILITY, USER_SCENARIO
from .simulation import PlantFactory


def first_plant_factory(plant: Any) -> PlantFactory:
    """A plant factory that hands out ``plant`` once (the user's own, with its loads), then
    builds new plants of the model (``workbench.plant.build_plant``) for restarts."""
    handed = []

    def factory(model: Model, **options: Any) -> Any:
        if not handed and model is plant.model:
            handed.append(plant)
            return plant
        return build_plant(model, **options)

    return factory


def is_plant(subject: Any) -> bool:
    """A plant: it steps and takes loads (``BicyclePlant`` or a stand-in)."""
    return all(hasattr(subject, name) for name in ("step", "add_load", "model", "reset"))


def workbench_for(subject: Any, options: WorkbenchOptions) -> Workbench:
    """The (not yet started) workbench showing ``subject`` (module docstring)."""
    if subject is None or isinstance(subject, (str, Path)):
        name = options.model if subject is None else str(subject)
        return Workbench(replace(options, model=name))
    if isinstance(subject, Model):
        return Workbench(options, model=subject)
    if is_plant(subject):
        return Workbench(options, model=subject.model,
                         plant_factory=first_plant_factory(subject))
    if isinstance(subject, Scenario):
        return Workbench(options, scenario=subject)
    raise ModelError("serve() shows a model (name, path or Model), a plant or a scenario",
                     field="serve", value=type(subject).__name__)


def serve(subject: Any = None, *, host: str = DEFAULT_HOST, port: int = 8080,
          scenario: str | None = None, course: str | None = None,
          seconds: float | None = None, block: bool = True, shared: bool = False,
          max_sessions: int | None = None) -> Workbench:
    """Open the live browser view of ``subject`` (module docstring) and return the workbench.

    ``scenario`` is the workbench's menu entry to start in (default "Your scenario" for a
    ``Scenario``, else Self-stability), ``course`` a course file for its
    time trial (default: the workbench's), ``seconds`` how long to serve with ``block``;
    ``shared`` one simulation for every tab (presenter mode), else one per tab, at most
    ``max_sessions`` (default from the core count). A plant is one object, the user's own:
    it is always served in presenter mode, every tab following it."""
    shared = shared or is_plant(subject)
    if scenario is None:
        scenario = USER_SCENARIO if isinstance(subject, Scenario) else SELF_STABILITY
    options = WorkbenchOptions(host=host, port=port, scenario=scenario, shared=shared,
                               max_sessions=max_sessions)
    if course is not None:
        options = replace(options, course=course)
    workbench = workbench_for(subject, options).start()
    mode = "presenter mode: one simulation for every tab" if shared else \
        f"a simulation per tab, at most {workbench.max_sessions}"
    print(f"Cycling dynamics workbench: open {workbench.url}  ({mode}; Ctrl-C stops it)",
          flush=True)
    if not block:
        return workbench
    try:
        deadline = None if seconds is None else time.monotonic() + seconds
        while deadline is None or time.monotonic() < deadline:
            time.sleep(0.2)
    finally:
        workbench.stop()
    return workbench
