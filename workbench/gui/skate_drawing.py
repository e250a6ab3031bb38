"""A drawing of a bicycle the 3D plant cannot carry (the two-mass-skate bicycle of Kooijman,
Meijaard, Papadopoulos, Ruina & Schwab 2011, Science 332:339): its point masses as spheres
(radius growing with the cube root of the mass), its rear frame and front assembly as lines,
its steer axis, and its two skates (the rear one fixed to the rear frame, the front one
turning with the steer). The mode animation poses it with the model's own linear
kinematics (``workbench.reduced.mode_poses.linear_points``) when a lesson shows such a
bicycle, instead of the plant's bicycle, whose parameters are not the ones animated.

Everything is under ``/world/bicycle/linear_drawing``; call from viser's event loop.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import viser
from numpy.typing import NDArray

from ..model.bodies import benchmark_bodies
from ..model.files import Model
from ..reduced.mode_poses import STEERED_GROUPS, linear_points
from .scene import GROUP_COLOURS

ROOT = "/world/bicycle/linear_drawing"
SPHERE_RADIUS = 0.05
"""Radius (m) of a 1 kg point mass's sphere (r = SPHERE_RADIUS (m / 1 kg)^(1/3))."""
SKATE_HALF_LENGTH = 0.15
"""Half the drawn length (m) of a skate, along the bicycle."""
SKATE_COLOUR = (40, 40, 40)


def drawing_segments(model: Model) -> dict[str, tuple[NDArray[np.float64], NDArray[np.bool_]]]:
    """The drawing's line segments in the reference configuration (world axes, rear contact
    at the origin): name -> (segments (k, 2, 3), steered (k,)) for ``rear`` (rear contact
    to the rear mass, rear mass to the top of the steer axis), ``front`` (front contact to
    the front mass, the front mass to the steer axis, the steer axis) and ``skates``."""
    p = model.benchmark
    coms = {body.group: np.asarray(body.com, dtype=float) for body in benchmark_bodies(p)}
    rear_mass, front_mass = coms["rear_frame"], coms["front_frame"]
    axis = np.array([-math.sin(p.lam), 0.0, math.cos(p.lam)])
    foot = np.array([p.w + p.c, 0.0, 0.0])
    top = foot + (max(rear_mass[2], front_mass[2]) + 0.15) / math.cos(p.lam) * axis
    on_axis = foot + float((front_mass - foot) @ axis) * axis
    rear_contact, front_contact = np.zeros(3), np.array([p.w, 0.0, 0.0])
    along = np.array([SKATE_HALF_LENGTH, 0.0, 0.0])
    return {
        "rear": (np.array([[rear_contact, rear_mass], [rear_mass, top]]),
                 np.array([False, False])),
        "front": (np.array([[front_contact, front_mass], [front_mass, on_axis], [foot, top]]),
                  np.array([True, True, True])),
        "skates": (np.array([[rear_contact - along, rear_contact + along],
                             [front_contact - along, front_contact + along]]),
                   np.array([False, True])),
    }


class LinearDrawing:
    """The drawing's scene nodes for ``model``; ``show`` poses them, ``remove`` deletes them."""

    def __init__(self, scene: viser.SceneApi, model: Model) -> None:
        self.model = model
        self.segments = drawing_segments(model)
        self.root = scene.add_frame(ROOT, show_axes=False)
        colours = {"rear": GROUP_COLOURS["rear_frame"], "front": GROUP_COLOURS["front_frame"],
                   "skates": SKATE_COLOUR}
        self.lines: dict[str, Any] = {
            name: scene.add_line_segments(f"{ROOT}/{name}", points=segments,
                                          colors=colours[name],
                                          thickness=0.03 if name == "skates" else 0.015)
            for name, (segments, _) in self.segments.items()}
        self.masses: list[tuple[NDArray[np.float64], bool, Any]] = []
        for body in benchmark_bodies(model.benchmark):
            if body.mass > 0.0:
                node = scene.add_icosphere(
                    f"{ROOT}/{body.name}", radius=SPHERE_RADIUS * body.mass ** (1.0 / 3.0),
                    color=GROUP_COLOURS.get(body.group, (128, 128, 128)),
                    position=tuple(float(v) for v in body.com), cast_shadow=False,
                    receive_shadow=False)
                self.masses.append((np.asarray(body.com, dtype=float),
                                    body.group in STEERED_GROUPS, node))
        self.drawn: dict[str, NDArray[np.float64]] = {}
        """Name -> the points last drawn (segments (k, 2, 3); ``masses`` (n, 3))."""

    def show(self, *, roll: float, steer: float, yaw: float = 0.0,
             lateral: float = 0.0) -> None:
        """Pose the drawing at world ``roll``, ``steer``, ``yaw`` (rad), ``lateral`` (m)."""
        p = self.model.benchmark
        for name, (segments, steered) in self.segments.items():
            moved = linear_points(segments.reshape(-1, 3), np.repeat(steered, 2), p,
                                  roll=roll, steer=steer, yaw=yaw, lateral=lateral)
            self.drawn[name] = moved.reshape(segments.shape)
            self.lines[name].points = self.drawn[name]
        if self.masses:
            points = np.array([com for com, _, _ in self.masses])
            steered = np.array([front for _, front, _ in self.masses])
            self.drawn["masses"] = linear_points(points, steered, p, roll=roll, steer=steer,
                                                 yaw=yaw, lateral=lateral)
            for (_, _, node), position in zip(self.masses, self.drawn["masses"]):
                node.position = tuple(float(v) for v in position)

    def remove(self) -> None:
        """Delete the drawing's nodes."""
        for node in (*self.lines.values(), *(node for _, _, node in self.masses), self.root):
            node.remove()
