"""The wind in the scene and in words: an arrow blowing from where the wind comes from, its
length growing with the speed, and a readout of the headwind, tailwind and crosswind on the
current heading (``workbench.components.relative_wind``).

The arrow hangs above and upwind of the bicycle (under ``/world/bicycle``), pointing along the
wind's velocity (``workbench.components.drag.wind_vector``), ``ARROW_PER_MPS`` metres per m/s.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import viser

from ..components.drag import wind_vector
from ..components.relative_wind import CALM, wind_components

ARROW_PER_MPS = 0.15
ARROW_MAX = 3.0
ARROW_COLOUR = (40, 160, 220)
ARROW_HEAD = np.array([0.5, 0.0, 2.2])
"""Where the arrow's head points (m, relative to the bicycle's origin): above the bicycle."""


def wind_arrow(speed: float, from_deg: float) -> np.ndarray:
    """Arrow points (1, 2, 3): along the wind's velocity, ending above the bicycle."""
    velocity = wind_vector(speed, from_deg)
    length = min(speed * ARROW_PER_MPS, ARROW_MAX)
    direction = velocity / max(float(np.linalg.norm(velocity)), 1e-12)
    return np.array([[ARROW_HEAD - length * direction, ARROW_HEAD]])


def wind_readout(speed: float, from_deg: float, heading: float, modelled: bool) -> str:
    """``Wind 5.0 m/s from 90 deg: headwind 5.0 m/s, no crosswind`` (or why there is none)."""
    if not modelled:
        return "Wind: not modelled in this scenario"
    components = wind_components(speed, from_deg, heading)
    if speed < CALM:
        return "Wind: calm"
    return f"Wind {speed:.1f} m/s from {from_deg:.0f} deg: {components.describe()}"


class WindView:
    """The arrow, its label and the one-line readout (``frame`` each drawn frame)."""

    def __init__(self, gui: viser.GuiApi, scene: viser.SceneApi, *, order: float) -> None:
        self.readout = gui.add_markdown("Wind: calm", order=order)
        self.arrow = scene.add_arrows("/world/bicycle/wind_arrow", points=np.zeros((1, 2, 3)),
                                      colors=ARROW_COLOUR, shaft_radius=0.025,
                                      head_radius=0.07, head_length=0.15, visible=False)
        self.label = scene.add_label("/world/bicycle/wind_label", "wind", visible=False)
        self.shown: tuple[float, float] | None = None

    def frame(self, settings: Any, heading: float, modelled: bool) -> None:
        """Update the arrow (when the wind changed) and the readout (when its text did)."""
        speed, from_deg = float(settings.wind_speed), float(settings.wind_from_deg)
        visible = modelled and speed >= CALM
        if visible and self.shown != (speed, from_deg):
            points = wind_arrow(speed, from_deg)
            self.arrow.points = points
            self.label.position = tuple(points[0, 0])
            self.label.text = f"wind {speed:.1f} m/s from {from_deg:.0f} deg"
            self.shown = (speed, from_deg)
        if self.arrow.visible != visible:
            self.arrow.visible = visible
            self.label.visible = visible
        text = wind_readout(speed, from_deg, heading, modelled)
        if self.readout.content != text:
            self.readout.content = text
