"""Two bicycles side by side: pin the current design, then change it.

"Pin this design" keeps the design the eigenvalue plot shows now (and across a change of
model on the Model menu, ``workbench.gui.model_menu``): its eigenvalue curves stay
on that plot (lighter, dashed: ``EigenPlot.set_pinned``), a translucent ghost of its bodies
stays in the scene in the live bicycle's pose (its roll, steer and heading, placed by the
pinned design's own linear kinematics: ``workbench.reduced.mode_poses.linear_poses``, so
the pinned design's steer axis turns its front), and a
table of the differences, current against pinned (``workbench.reduced.comparison``), is kept
up to date as the design changes. "Unpin" removes all three.

The table is computed on the eigen worker's thread (``eigen_ready``) and everything is drawn
on viser's event loop through the session's writer.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from typing import Any

import numpy as np
import viser

from ..model.bodies import RigidBody
from ..model.files import Model
from ..reduced.comparison import DesignComparison, compare_designs
from ..reduced.mode_poses import linear_poses
from ..reduced.whipple import EigenResult
from .plots import EigenPlot
from .scene import principal_frame, quaternions_wxyz

GHOST_COLOUR = (120, 140, 170)
GHOST_OPACITY = 0.3
POSE_STEP = 1e-4
"""Smallest change of roll, steer or yaw (rad) that moves the ghost (fewer messages)."""

NO_PIN_TEXT = ("**Compare two designs.** Press *Pin this design*, then change the trail, "
               "head angle, rider mass or the Model: the pinned design's eigenvalues stay "
               "on the plot (dashed) and its ghost in the scene.")


def _value(x: float | None, digits: int) -> str:
    if x is None:
        return "none"
    return "open" if not math.isfinite(x) else f"{x:.{digits}f}"


ROW_LABELS = {"weave_speed": "Weave speed", "capsize_speed": "Capsize speed",
              "stable_from": "Self-stable from", "stable_to": "Self-stable to",
              "stable_width": "Stable range width", "total_mass": "Total mass",
              "trail": "Trail", "head_angle_deg": "Head angle"}


def comparison_markdown(comparison: DesignComparison) -> str:
    """The difference table as markdown: quantity, pinned, current, current - pinned, under
    a line naming both bicycles when the model changed (the Model menu)."""
    lines = [] if comparison.pinned_name == comparison.current_name else [
        f"pinned **{comparison.pinned_name}**, current **{comparison.current_name}**", ""]
    lines += ["| | pinned | current | change |", "|---|---|---|---|"]
    for row in comparison.rows:
        digits = 3 if row.unit == "m" else (1 if row.unit == "deg" else 2)
        change = row.difference
        shown = "" if change is None else f"{change:+.{digits}f}"
        lines.append(f"| {ROW_LABELS.get(row.quantity, row.quantity)} ({row.unit}) | "
                     f"{_value(row.pinned, digits)} | {_value(row.current, digits)} | {shown} |")
    return "\n".join(lines)


class PinnedDesign:
    """Pin / Unpin buttons, the ghost bicycle, the pinned eigenvalue curves and the table.

    ``current()`` returns the model and eigen result shown now (None before the first sweep);
    ``bodies_of(model)`` the model's rigid bodies in the reference configuration."""

    def __init__(self, gui: viser.GuiApi, scene: viser.SceneApi, eigen_plot: EigenPlot, *,
                 current: Callable[[], tuple[Model | None, EigenResult | None]],
                 bodies_of: Callable[[Model], list[RigidBody]],
                 write: Callable[[Callable[[], Any]], Any], order: float | None = None) -> None:
        self.scene = scene
        self.eigen_plot = eigen_plot
        self.current = current
        self.bodies_of = bodies_of
        self.write = write
        self._lock = threading.Lock()
        self.pinned: tuple[Model, EigenResult] | None = None
        self.comparison: DesignComparison | None = None
        self.ghost: Any = None
        self.ghost_bodies: dict[str, tuple[RigidBody, np.ndarray, Any]] = {}
        """Name -> (pinned body, its principal axes, its scene node)."""
        self.ghost_pinned: Model | None = None
        self.ghost_pose: tuple[float, float, float] | None = None
        """(roll, steer, yaw) in rad the ghost was last drawn at."""
        self.folder = gui.add_folder("Compare designs", order=order)
        with self.folder:
            self.pin_button = gui.add_button("Pin this design")
            self.unpin_button = gui.add_button("Unpin", disabled=True)
            self.table = gui.add_markdown(NO_PIN_TEXT)
        self.pin_button.on_click(lambda _: self.pin())
        self.unpin_button.on_click(lambda _: self.unpin())

    # -- from any thread ------------------------------------------------------------------
    def pin(self) -> bool:
        """Pin the design shown now; False if its eigenvalues are not computed yet."""
        model, result = self.current()
        if model is None or result is None:
            return False
        comparison = compare_designs(model, model)
        with self._lock:
            self.pinned = (model, result)
            self.comparison = comparison
        self.write(lambda: self._draw_pinned(model, result, comparison))
        return True

    def unpin(self) -> None:
        """Forget the pinned design and remove its curves, ghost and table."""
        with self._lock:
            self.pinned = None
            self.comparison = None
        self.write(self._draw_unpinned)

    def eigen_ready(self, model: Model) -> None:
        """A new current design (on the eigen worker's thread): recompute the table."""
        with self._lock:
            pinned = self.pinned
        if pinned is None:
            return
        comparison = compare_designs(pinned[0], model)
        with self._lock:
            if self.pinned is not pinned:
                return
            self.comparison = comparison
        self.write(lambda: self._draw_table(comparison))

    # -- on viser's event loop ------------------------------------------------------------
    def _draw_pinned(self, model: Model, result: EigenResult,
                     comparison: DesignComparison) -> None:
        self.eigen_plot.set_pinned(result)
        self._draw_ghost(model)
        self._draw_table(comparison)
        self.unpin_button.disabled = False
        self.pin_button.label = "Pin this design again"

    def _draw_unpinned(self) -> None:
        self.eigen_plot.set_pinned(None)
        if self.ghost is not None:
            self.ghost.remove()
            self.ghost = None
        self.ghost_bodies, self.ghost_pinned, self.ghost_pose = {}, None, None
        self.table.content = NO_PIN_TEXT
        self.unpin_button.disabled = True
        self.pin_button.label = "Pin this design"

    def _draw_table(self, comparison: DesignComparison) -> None:
        self.table.content = comparison_markdown(comparison)

    def _draw_ghost(self, model: Model) -> None:
        """The pinned bodies as translucent ellipsoids under ``/world/bicycle/ghost``."""
        if self.ghost is not None:
            self.ghost.remove()
        self.ghost = self.scene.add_frame("/world/bicycle/ghost", show_axes=False)
        self.ghost_bodies, self.ghost_pinned, self.ghost_pose = {}, model, None
        for body in self.bodies_of(model):
            semi_axes, axes = principal_frame(body)
            node = self.scene.add_icosphere(
                f"/world/bicycle/ghost/{body.name}", radius=1.0, color=GHOST_COLOUR,
                scale=tuple(float(a) for a in semi_axes), wxyz=tuple(quaternions_wxyz(axes)),
                position=tuple(float(v) for v in np.asarray(body.com)), subdivisions=2,
                opacity=GHOST_OPACITY, cast_shadow=False, receive_shadow=False)
            self.ghost_bodies[body.name] = (body, axes, node)

    def frame(self, yaw: float, roll: float = 0.0, steer: float = 0.0) -> None:
        """Put the ghost in the live bicycle's pose (each drawn frame): ``roll`` and ``steer``
        (world, rad) and heading ``yaw``, through the pinned design's linear kinematics."""
        if self.ghost is None or self.ghost_pinned is None:
            return
        pose = (float(roll), float(steer), float(yaw))
        if self.ghost_pose is not None and \
                max(abs(a - b) for a, b in zip(pose, self.ghost_pose)) < POSE_STEP:
            return
        self.ghost_pose = pose
        bodies = [body for body, _, _ in self.ghost_bodies.values()]
        poses = linear_poses(bodies, self.ghost_pinned.benchmark, roll=pose[0], steer=pose[1],
                             yaw=pose[2])
        for name, (position, rotation) in poses.items():
            _, axes, node = self.ghost_bodies[name]
            node.position = tuple(float(v) for v in position)
            node.wxyz = tuple(float(q) for q in quaternions_wxyz(rotation @ axes))
