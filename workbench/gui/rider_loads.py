"""``RiderLoads``: the handles the page needs on a run's tyres, rider and air, and how the
sliders' power, CdA and wind reach them between steps."""

from __future__ import annotations

from typing import Any, Iterable

import numpy as np

from ..components.drag import Wind
from .scenario_menu import AIR_AND_POWER_FIELDS
from .settings import Settings


class RiderLoads:
    """A riding run's tyres, rider and air, as the run built them
    (``workbench.scenario.build``): the slip-based tyre forces (paper §6), the balance or
    path-following steer torque (paper §3.5), the crank power (torque P / omega), the gears,
    and drag with wind at the centre of pressure (F = 1/2 rho CdA |v_a| v_a, paper §5.3).
    ``update`` carries the sliders' power, CdA and wind over to them (those of ``fields``;
    a run without a rider on the crank power has no ``power`` or ``air``)."""

    def __init__(self, rig: Any, settings: Settings,
                 fields: Iterable[str] = AIR_AND_POWER_FIELDS) -> None:
        self.tyres, self.balance, self.steering = rig.tyres, rig.balance, rig.steering
        self.power, self.air, self.gears = rig.power, rig.aero, rig.gears
        self.update(settings, fields)

    def update(self, settings: Settings, fields: Iterable[str] = AIR_AND_POWER_FIELDS) -> None:
        """Take ``settings``' values of ``fields`` (power, CdA, wind speed and direction)
        from the next step on."""
        chosen = set(fields)
        if self.power is not None and "power" in chosen:
            self.power.power = float(settings.power)
        if self.air is not None:
            if "cda" in chosen:
                self.air.cda = float(settings.cda)
            if chosen & {"wind_speed", "wind_from_deg"}:
                self.air.wind = Wind.constant(settings.wind_speed, settings.wind_from_deg)

    def readouts(self) -> dict[str, str]:
        """Gear, power delivered, air speed and drag, for the readout table (those the run
        has)."""
        rows: dict[str, str] = {}
        if self.gears is not None:
            rows["Gear"] = self.gears.gear
        if self.power is not None:
            rows["Power"] = f"{self.power.last_power:.0f} W"
        if self.air is not None:
            rows["Air speed"] = f"{self.air.apparent_speed:.2f} m/s"
            rows["Drag"] = f"{float(np.linalg.norm(self.air.force)):.1f} N"
        return rows
