"""The road of the user's scenario (``workbench.serve(scenario)``), drawn while it is
selected: a 3 m wide ribbon at the road's height (``workbench.scenario.build.road_surface``,
the surface the plant rides), shaded by height, under ``/world/scenario_road``.

A course road is drawn along its course (the start at the origin, as the plant places it);
any other surface (a sine road, a grade) along the start heading for the distance the run
covers at its start speed (at most ``MAX_LENGTH``). A flat road is the ground grid itself.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import trimesh
import viser
from numpy.typing import NDArray

from ..plant.road_surface import FlatRoad
from .polyline import simplified_indices
from .scene import COURSE_BELOW, ribbon_mesh

SPACING = 0.1
"""Metres between the ribbon's cross-sections (20 along the 2 m sine road's wavelength)."""

MAX_LENGTH = 400.0
"""Longest ribbon (m) of a surface without a course."""

BEHIND = 10.0
"""The ribbon starts this far (m) behind the start."""

BELOW = 0.002
"""The ribbon of a surface is drawn this far (m) below the road, so the tyres show on it
(a course's ribbon ``COURSE_BELOW``, the tolerance of its simplified centre line)."""


def ribbon(centre: NDArray[np.float64], heading: NDArray[np.float64]) -> trimesh.Trimesh:
    """A ribbon ``ROAD_HALF_WIDTH`` either side of the centre line ``centre`` (N x 3, world
    axes) with the local ``heading`` (rad), grey shaded lighter where it is higher."""
    z = centre[:, 2]
    span = float(np.ptp(z))
    shade = 0.5 if span < 1e-9 else (z - z.min()) / span
    grey = np.clip(110.0 + 100.0 * np.broadcast_to(shade, z.shape), 0, 255)[:, None]
    rgba = np.concatenate([np.repeat(grey, 3, axis=1), np.full((len(z), 1), 255.0)],
                          axis=1).astype(np.uint8)
    return ribbon_mesh(centre, heading, rgba)


def road_centre_line(surface: Any, course: Any, *, start: tuple[float, float],
                     heading: float, length: float
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """(centre line N x 3, heading N) of the road to draw, or None for a flat road."""
    if course is not None:  # the course points the drawing needs (``polyline``)
        full = np.stack([np.asarray(course.x, dtype=float) - course.x[0],
                         np.asarray(course.y, dtype=float) - course.y[0],
                         np.asarray(course.z, dtype=float) - course.z[0] - COURSE_BELOW],
                        axis=1)
        kept = simplified_indices(full)
        return full[kept], np.asarray(course.heading, dtype=float)[kept]
    if isinstance(surface, FlatRoad):
        return None
    end = min(length, MAX_LENGTH)
    s = np.linspace(-BEHIND, end, math.ceil((end + BEHIND) / SPACING) + 1)
    x = start[0] + s * math.cos(heading)
    y = start[1] + s * math.sin(heading)
    z = np.array([surface.height(a, b) for a, b in zip(x, y)]) - BELOW
    return np.stack([x, y, z], axis=1), np.full(len(s), heading)


class RoadView:
    """The ribbon of the user's scenario's road, shown while "Your scenario" is selected."""

    def __init__(self, scene: viser.SceneApi) -> None:
        self.scene = scene
        self.node: Any = None
        self.drawn: Any = None
        """The road spec drawn (the user's scenario's ``road``), None when none is."""

    def frame(self, simulation: Any) -> None:
        """On viser's event loop: draw the road when the user's scenario is selected (once
        per road), remove it when another scenario is."""
        user = simulation.user_scenario if simulation.on_user_scenario else None
        road = None if user is None else user.road
        if road is self.drawn:
            return
        if self.node is not None:
            self.node.remove()
            self.node = None
        self.drawn = road
        if user is None:
            return
        initial = user.initial
        heading = initial.heading if initial.heading is not None else \
            float(getattr(simulation.road, "start_heading", 0.0))  # as the run places it
        line = road_centre_line(simulation.road, simulation.session.rig.course,
                                start=(initial.x, initial.y), heading=heading,
                                length=initial.speed * user.time_limit * 1.2 + 10.0)
        if line is not None:
            self.node = self.scene.add_mesh_trimesh("/world/scenario_road", ribbon(*line))
