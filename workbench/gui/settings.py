"""``Settings``: everything the user can set on the page, checked against its slider."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Iterable

from ..core.errors import ModelError
from ..scenario.library import LAUNCH_ROLL_RATE
from .scenario_menu import SCENARIOS, SELF_STABILITY
from .slider_limits import LIMITS, checked_number

MODEL_FIELDS = ("trail", "head_angle_deg", "rider_mass")
"""Settings that change the model: the plant is rebuilt keeping its state."""


@dataclass(frozen=True)
class Settings:
    """Everything the user can set, in SI units except the labelled degrees."""

    scenario: str = SELF_STABILITY
    trail: float = 0.08
    head_angle_deg: float = 72.0
    launch_speed: float = 5.0
    wind_speed: float = 0.0
    wind_from_deg: float = 0.0
    power: float = 200.0
    rider_mass: float = 70.0
    cda: float = 0.37
    launch_roll_rate: float = LAUNCH_ROLL_RATE

    def with_value(self, name: str, value: Any,
                   scenarios: Iterable[str] = SCENARIOS) -> "Settings":
        """A copy with ``name`` set to ``value``; ModelError for an unknown field, a scenario
        not among ``scenarios`` or a value outside its slider range (or not a finite
        number, ``workbench.gui.slider_limits.checked_number``)."""
        if name == "scenario":
            menu = tuple(scenarios)
            if value not in menu:
                raise ModelError(f"unknown scenario (available: {', '.join(menu)})",
                                 field="scenario", value=value)
            return replace(self, scenario=str(value))
        if name not in LIMITS:
            raise ModelError("not a setting", field=name, value=value)
        return replace(self, **{name: checked_number(name, value, LIMITS[name])})
