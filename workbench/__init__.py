"""Cycling dynamics workbench: a 3D forward-dynamics model of road cycling.

The library API, used by the command line, the browser workbench and scripts alike:

>>> import workbench
>>> model = workbench.load_model("benchmark")
>>> result = workbench.eigen(model, [4.0, 5.0])
>>> round(result.weave_speed, 4)
4.2924

Each name is imported on first use (``__getattr__``), so ``import workbench`` stays cheap and
a script pays only for what it touches (``docs/architecture.md``, "Public API"):

- ``load_model(name_or_path)``, ``adjust_geometry(model, trail=, head_angle_deg=)``, ``Model``,
  ``BenchmarkParameters``, ``ModelError``;
- ``eigen(model, speeds)`` -> ``EigenResult`` (the linear Whipple model, Meijaard 2007);
- ``build_plant(model, ...)``: the nonlinear DART plant;
- ``read_ride(path)``, ``fit_aero(ride, mass=...)`` (CdA and Crr by virtual elevation),
  ``predict_ride(ride, mass=...)``;
- ``read_course(path)``;
- ``serve(model_plant_or_scenario)``: the live browser view (as MuJoCo's ``launch_passive``);
- ``Scenario``, ``run``, ``Simulation``, ``Run``: a scenario as data, the one run loop and its
  result (``workbench.scenario``, ``docs/scenarios.md``).
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any

PUBLIC = {
    "BenchmarkParameters": ("workbench.model.benchmark", "BenchmarkParameters"),
    "EigenResult": ("workbench.reduced.whipple", "EigenResult"),
    "Model": ("workbench.model.files", "Model"),
    "adjust_geometry": ("workbench.model.geometry", "adjust_geometry"),
    "ModelError": ("workbench.core.errors", "ModelError"),
    "build_plant": ("workbench.plant", "build_plant"),
    "eigen": ("workbench.reduced.model_eigen", "eigen"),
    "fit_aero": ("workbench.rides.aero_fit", "fit_ride_aero"),
    "load_model": ("workbench.model.files", "load_model"),
    "predict_ride": ("workbench.experiments.time_trial", "predict_ride"),
    "read_course": ("workbench.course.course_files", "read_course"),
    "read_ride": ("workbench.recordings.ride_files", "read_ride"),
    "serve": ("workbench.gui.serve", "serve"),
    "Scenario": ("workbench.scenario.scenario", "Scenario"),
    "run": ("workbench.scenario.simulation", "run"),
    "Simulation": ("workbench.scenario.simulation", "Simulation"),
    "Run": ("workbench.scenario.result", "Run"),
}
"""Public name -> (module, attribute) it is imported from on first use."""

__all__ = sorted(PUBLIC)


def __getattr__(name: str) -> Any:
    """Import a public name on first use (PEP 562) and keep it in the module."""
    if name not in PUBLIC:
        raise AttributeError(f"module 'workbench' has no attribute {name!r}")
    module_name, attribute = PUBLIC[name]
    value = getattr(importlib.import_module(module_name), attribute, None)
    if value is None or isinstance(value, ModuleType):  # a submodule, not the name
        raise AttributeError(f"workbench.{name} is not available yet ({module_name} has no "
                             f"{attribute!r})")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(PUBLIC))
