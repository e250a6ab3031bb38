"""``Snapshot``: one drawable state of the GUI's simulation, as plain arrays."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class Snapshot:
    """One drawable state: plain arrays, safe to hand to another thread.

    ``contact_forces`` are the ground forces on the wheels (N, world axes) at
    ``contact_points``; ``lateral_force`` and ``camber`` are (front, rear): the force along
    each wheel's lateral direction and the wheel's camber (rad, positive leaning right);
    ``slip`` the slip angles (rad, zero on the rolling plant). On the tyre plant the forces
    are the tyre model's. ``pushing`` is True while a push acts (the page's or the
    scenario's), ``push_force`` their sum (N, positive to the bicycle's left);
    ``road_height`` is the road's height under the rear contact (m).
    """

    time: float
    status: str
    reason: str
    body_names: tuple[str, ...]
    body_positions: NDArray[np.float64]
    body_rotations: NDArray[np.float64]
    centre_of_mass: NDArray[np.float64]
    steer_axis: NDArray[np.float64]
    contact_points: NDArray[np.float64]
    contact_forces: NDArray[np.float64]
    roll: float
    steer: float
    speed: float
    yaw: float
    position: NDArray[np.float64]
    distance: float
    cadence_rpm: float
    pushing: bool
    lateral_force: tuple[float, float] = (0.0, 0.0)
    camber: tuple[float, float] = (0.0, 0.0)
    slip: tuple[float, float] = (0.0, 0.0)
    readouts: dict[str, str] = field(default_factory=dict)
    stop_time: float = math.nan
    """When the run stopped (fell, blew up), in its own clock; NaN while running."""
    push_force: float = 0.0
    road_height: float = 0.0


def format_duration(seconds: float) -> str:
    """Seconds as ``m:ss.s`` (``--`` for NaN: did not finish)."""
    if not math.isfinite(seconds):
        return "--"
    minutes, rest = divmod(seconds, 60.0)
    return f"{int(minutes)}:{rest:04.1f}"
