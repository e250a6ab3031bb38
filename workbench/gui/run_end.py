"""How a browser run ends and how fast it goes over the ground, in the run's own clock.

A capsizing bicycle's steer runs away (a reading of -231 deg in issue 13): a real head tube has a
stop, so the run is declared fallen once the steer passes ``STEER_STOP``. The plant's own fall
reasons carry the plant's time stamp, which restarts at a geometry rebuild; the message shown
keeps the run's clock instead. "Speed" on the page is the ground speed along the heading (the
rear contact point's displacement over a step, projected on (cos yaw, sin yaw), per second),
not the rear hub's velocity, which swings during a capsize.
"""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np

STEER_STOP = math.radians(60.0)
"""The head tube's steer stop (rad): past it the bicycle is declared fallen."""


class RunEnd:
    """The fall (or blow-up) of the current run, recorded once, and the ground speed."""

    def __init__(self) -> None:
        self.stopped: tuple[str, float, str] | None = None
        self.ground_speed: float | None = None

    def reset(self) -> None:
        """A new run: nothing stopped, no step yet."""
        self.stopped = None
        self.ground_speed = None

    @property
    def stop_time(self) -> float | None:
        """Simulated time (s, the run's clock) of the fall or blow-up, None while running."""
        return None if self.stopped is None else self.stopped[1]

    def after_step(self, plant: Any, time: float, moved: np.ndarray, elapsed: float) -> None:
        """After a step of ``elapsed`` seconds that moved the rear contact by ``moved`` (m, x
        and y): update the ground speed and record a fall at ``time`` (the run's clock): the
        plant's status, or the steer past ``STEER_STOP``."""
        if elapsed > 0.0:
            yaw = float(plant.yaw)
            self.ground_speed = float(np.asarray(moved) @ (math.cos(yaw), math.sin(yaw))) \
                / elapsed
        if self.stopped is not None:
            return
        if plant.status != "running":
            reason = re.sub(r"\s*at t = [-+0-9.eE]+ s", "", str(plant.status_reason or ""))
            self.stopped = (str(plant.status), time, reason)
        elif abs(float(plant.steer)) > STEER_STOP:
            self.stopped = ("fallen", time,
                            f"|steer| passed the {math.degrees(STEER_STOP):.0f} deg stop")

    def forward_speed(self, plant: Any) -> float:
        """Ground speed along the heading (m/s); the plant's speed before the first step."""
        return float(plant.speed) if self.ground_speed is None else self.ground_speed
