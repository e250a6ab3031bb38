"""The push's size and duration as number inputs, the Push button's label showing them, and an
arrow at the point of application while the push acts.

The push is ``workbench.loads.timed.LateralPush`` at the system's centre of mass on the rear
frame (``workbench.gui.simulation``), positive towards the bicycle's left. The arrow ends at
the centre of mass and comes from the side it pushes from, ``ARROW_PER_NEWTON`` long per
newton (between ``ARROW_MIN`` and ``ARROW_MAX``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser

from ..core.errors import ModelError
from .controls import Controls

PUSH_FORCE_RANGE = (-200.0, 200.0)
"""Push size (N): up to 200 N either way (positive to the left)."""

PUSH_DURATION_RANGE = (0.01, 2.0)
"""Push duration (s)."""

ARROW_PER_NEWTON = 0.01
ARROW_MIN, ARROW_MAX = 0.15, 1.2
ARROW_COLOUR = (255, 140, 0)


@dataclass(frozen=True)
class PushSize:
    """A checked push: ``force`` N (positive to the left) for ``duration`` s."""

    force: float
    duration: float

    @classmethod
    def checked(cls, force: Any, duration: Any) -> PushSize:
        """ModelError naming the field unless both are finite and inside their ranges."""
        values = []
        for name, value, (low, high) in (("push_force", force, PUSH_FORCE_RANGE),
                                         ("push_duration", duration, PUSH_DURATION_RANGE)):
            try:
                number = float(value)
            except (TypeError, ValueError):
                raise ModelError("must be a number", field=name, value=value) from None
            if not (math.isfinite(number) and low <= number <= high):
                raise ModelError(f"must be between {low:g} and {high:g}", field=name,
                                 value=value)
            values.append(number)
        if values[0] == 0.0:
            raise ModelError("a push of 0 N does nothing", field="push_force", value=force)
        return cls(*values)

    @property
    def label(self) -> str:
        """The Push button's label, ``Push (10 N, 0.1 s)``."""
        return f"Push ({self.force:g} N, {self.duration:g} s)"


def push_arrow(centre_of_mass: np.ndarray, yaw: float, force: float) -> np.ndarray:
    """Arrow points (1, 2, 3): ending at ``centre_of_mass``, along the push (world axes)."""
    left = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
    length = min(max(abs(force) * ARROW_PER_NEWTON, ARROW_MIN), ARROW_MAX)
    direction = left * math.copysign(1.0, force)
    end = np.asarray(centre_of_mass, dtype=float)
    return np.array([[end - length * direction, end]])


class PushView:
    """The inputs (just below the Push button) and the arrow."""

    def __init__(self, gui: viser.GuiApi, scene: viser.SceneApi, controls: Controls, *,
                 write: Callable[[Callable[[], Any]], Any],
                 on_error: Callable[[str], None]) -> None:
        self.controls = controls
        self.write = write
        self.on_error = on_error
        self.size = PushSize(controls.push_force, controls.push_duration)
        self.pushed_force = self.size.force
        order = controls.push.order
        self.force_input = gui.add_number(
            "Push size (N)", self.size.force, min=PUSH_FORCE_RANGE[0], max=PUSH_FORCE_RANGE[1],
            step=1.0, order=order + 0.1, hint="positive pushes the bicycle to its left")
        self.duration_input = gui.add_number(
            "Push for (s)", self.size.duration, min=PUSH_DURATION_RANGE[0],
            max=PUSH_DURATION_RANGE[1], step=0.01, order=order + 0.2)
        self.force_input.on_update(lambda _: self.set_size(self.force_input.value,
                                                           self.duration_input.value))
        self.duration_input.on_update(lambda _: self.set_size(self.force_input.value,
                                                              self.duration_input.value))
        controls.push.on_click(lambda _: self._pushed())
        self.arrow = scene.add_arrows("/world/bicycle/push_arrow", points=np.zeros((1, 2, 3)),
                                      colors=ARROW_COLOUR, shaft_radius=0.015,
                                      head_radius=0.04, head_length=0.08, visible=False)

    def set_size(self, force: Any, duration: Any) -> bool:
        """Take a new push size (the next Push uses it); a refused one is said and the inputs
        go back to the last good size. Returns whether it was taken."""
        try:
            size = PushSize.checked(force, duration)
        except ModelError as error:
            self.on_error(str(error))
            good = self.size
            self.write(lambda: self._show(good))
            return False
        self.size = size
        self.controls.push_force, self.controls.push_duration = size.force, size.duration
        self.write(lambda: self._show(size))
        return True

    def _pushed(self) -> None:
        self.pushed_force = self.size.force

    def _show(self, size: PushSize) -> None:
        self.controls.push.label = size.label
        if self.force_input.value != size.force:
            self.force_input.value = size.force
        if self.duration_input.value != size.duration:
            self.duration_input.value = size.duration

    def frame(self, snapshot: Any, origin: np.ndarray) -> None:
        """Show the arrow while a push acts (``snapshot.pushing``: the page's or the
        scenario's, ``snapshot.push_force``), hide it after."""
        if snapshot.pushing:
            force = snapshot.push_force or self.pushed_force  # the scenario's or the page's
            self.arrow.points = push_arrow(snapshot.centre_of_mass - origin, snapshot.yaw,
                                           force)
            if not self.arrow.visible:
                self.arrow.visible = True
        elif self.arrow.visible:
            self.arrow.visible = False
