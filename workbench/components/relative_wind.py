"""The wind as the rider meets it: headwind and crosswind components on the current heading.

World axes (``workbench.core.frames``): x forward at heading 0 (east), y left (north), z up.
The wind velocity is ``workbench.components.drag.wind_vector`` (V_w = -W (sin theta, cos theta, 0)
for a wind from bearing theta); with the heading psi (rad from +x, counter-clockwise) the
rider's forward and left unit vectors are e_f = (cos psi, sin psi, 0) and e_l = (-sin psi,
cos psi, 0), so

    headwind = -V_w . e_f   (positive against the rider, negative a tailwind),
    crosswind = V_w . e_l   (positive blowing towards the rider's left: from the right).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.frames import WORLD_UP
from .drag import wind_vector

CALM = 0.05
"""Below this speed (m/s) a component is called nil in the readout."""


@dataclass(frozen=True)
class WindComponents:
    """Headwind and crosswind (m/s, signs as in the module docstring) of one wind."""

    speed: float
    from_deg: float
    headwind: float
    crosswind: float

    def describe(self) -> str:
        """``"headwind 3.0 m/s, crosswind 1.0 m/s from the right"`` (a tailwind is named so)."""
        if self.speed < CALM:
            return "calm"
        along = ("headwind" if self.headwind > 0 else "tailwind") + \
            f" {abs(self.headwind):.1f} m/s"
        if abs(self.headwind) < CALM:
            along = "no head- or tailwind"
        side = "from the right" if self.crosswind > 0 else "from the left"
        cross = f"crosswind {abs(self.crosswind):.1f} m/s {side}" \
            if abs(self.crosswind) >= CALM else "no crosswind"
        return f"{along}, {cross}"


def wind_components(speed: float, from_deg: float, heading: float) -> WindComponents:
    """Components of a wind of ``speed`` m/s from bearing ``from_deg`` (deg clockwise from
    north) for a rider heading ``heading`` rad (module docstring)."""
    wind = wind_vector(speed, from_deg)
    forward = np.array([math.cos(heading), math.sin(heading), 0.0])
    left = np.cross(WORLD_UP, forward)
    return WindComponents(speed=float(speed), from_deg=float(from_deg),
                          headwind=float(-wind @ forward), crosswind=float(wind @ left))
