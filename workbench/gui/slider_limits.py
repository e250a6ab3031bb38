"""The range, step and unit of each slider, and the one check of a number a slider sends.

``LIMITS`` are the simulation's sliders (``workbench.gui.settings.Settings``); the time
trial's pacing sliders have their own (``workbench.gui.pacing_ride.PACING_LIMITS``). Both are
checked by ``checked_number``: a finite number within the limit (a hair of rounding allowed),
else one ModelError naming the field and the value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..core.errors import ModelError

ROUNDING = 1e-9
"""How far outside its range a slider's value may be (a browser's float rounding)."""


@dataclass(frozen=True)
class Limit:
    """The range, step and unit of one setting, as its slider shows it."""

    low: float
    high: float
    step: float
    unit: str
    label: str


LIMITS: dict[str, Limit] = {
    "trail": Limit(-0.10, 0.20, 0.005, "m", "Trail (m)"),
    "head_angle_deg": Limit(60.0, 85.0, 0.5, "deg", "Head angle (deg)"),
    "launch_speed": Limit(0.5, 12.0, 0.1, "m/s", "Launch speed (m/s)"),
    "wind_speed": Limit(0.0, 20.0, 0.5, "m/s", "Wind speed (m/s)"),
    "wind_from_deg": Limit(0.0, 360.0, 5.0, "deg", "Wind from (deg)"),
    "power": Limit(0.0, 700.0, 5.0, "W", "Power (W)"),
    "rider_mass": Limit(40.0, 120.0, 1.0, "kg", "Rider mass (kg)"),
    "cda": Limit(0.15, 0.60, 0.005, "m^2", "CdA (m^2)"),
}
"""Slider ranges. Wind direction is where the wind blows from, clockwise from north."""


def checked_number(name: str, value: Any, limit: Limit) -> float:
    """``value`` as a float inside ``limit``; ModelError naming ``name`` and ``value`` if it
    is not a number, not finite, or outside the range ("must be between 0.5 and 12 m/s")."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ModelError("must be a number", field=name, value=value) from None
    if not math.isfinite(number) or \
            not limit.low - ROUNDING <= number <= limit.high + ROUNDING:
        raise ModelError(f"must be between {limit.low:g} and {limit.high:g} {limit.unit}",
                         field=name, value=value)
    return number
