"""Putting another bicycle on the page (a lesson's model), on the simulation thread.

``switch_model`` is what the loop does with a ``SetModel`` event: the simulation's base model
becomes ``model``; the trail, head angle and rider mass settings become the model's own (so
the sliders show it); the eigenvalue worker hears of it; and the next step launches it
(``Simulation.flush``: a pending reset with a pending model). A model the 3D plant cannot
carry (a skate wheel: ``plant_can_carry``) is refused with one ``ModelError`` and nothing
changes: the page shows such a bicycle on the eigenvalue plot only.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from ..core.errors import ModelError
from ..model.edits import geometry_of, rider_mass_of
from ..model.files import Model


def plant_can_carry(model: Model) -> bool:
    """False for a model with a massless skate wheel (``BenchmarkParameters.is_skate``, the
    two-mass-skate bicycle of Kooijman et al. 2011): the 3D plant cannot roll it."""
    return not any(model.benchmark.is_skate(wheel) for wheel in "RF")


def switch_model(simulation: Any, model: Model) -> None:
    """Make ``model`` the simulation's bicycle (module docstring); a ``gui.simulation
    .Simulation``. ModelError, and nothing changed, for a model the plant cannot carry."""
    if not plant_can_carry(model):
        raise ModelError("the 3D plant cannot roll a skate wheel: this bicycle is shown on "
                         "the eigenvalue plot only", field="model", value=model.name)
    trail, head = geometry_of(model)
    rider_mass = rider_mass_of(model)
    simulation.base_model = model
    simulation.settings = replace(simulation.settings, trail=trail, head_angle_deg=head,
                                  rider_mass=simulation.settings.rider_mass
                                  if rider_mass is None else rider_mass)
    simulation.pending_model = model
    simulation.pending_reset = True
    simulation.on_model_change(model)
