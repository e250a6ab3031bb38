"""The current run as columns, for the "Download CSV" button: one row per drawn frame since
the last reset (a time earlier than the last row starts a new run), at most ``MAX_ROWS``."""

from __future__ import annotations

import io
import math
from collections import deque
from typing import Any

COLUMNS = ("time_s", "distance_m", "x_m", "y_m", "speed_m_s", "roll_deg", "steer_deg",
           "yaw_deg", "front_lateral_force_n", "rear_lateral_force_n", "front_slip_deg",
           "rear_slip_deg", "front_camber_deg", "rear_camber_deg", "cadence_rpm", "pushing")
"""The CSV's header, SI units and degrees named in each column."""

MAX_ROWS = 60_000
"""33 minutes at 30 frames a second."""


class RunRecord:
    """Rows of ``COLUMNS`` from snapshots (``append``), written by ``to_csv``."""

    def __init__(self, max_rows: int = MAX_ROWS) -> None:
        self.rows: deque[tuple[float, ...]] = deque(maxlen=max_rows)

    def append(self, snapshot: Any) -> None:
        """Add a snapshot's row unless its time does not advance; an earlier time (a reset)
        starts a new run."""
        time = float(snapshot.time)
        if self.rows and time < self.rows[-1][0]:
            self.rows.clear()
        elif self.rows and time <= self.rows[-1][0]:
            return
        d = math.degrees
        self.rows.append((
            time, float(snapshot.distance), float(snapshot.position[0]),
            float(snapshot.position[1]), float(snapshot.speed), d(snapshot.roll),
            d(snapshot.steer), d(snapshot.yaw), float(snapshot.lateral_force[0]),
            float(snapshot.lateral_force[1]), d(snapshot.slip[0]), d(snapshot.slip[1]),
            d(snapshot.camber[0]), d(snapshot.camber[1]), float(snapshot.cadence_rpm),
            1.0 if snapshot.pushing else 0.0))

    def to_csv(self) -> bytes:
        """The run as CSV (header ``COLUMNS``, one row per frame), UTF-8."""
        out = io.StringIO()
        out.write(",".join(COLUMNS) + "\n")
        for row in list(self.rows):
            out.write(",".join(f"{v:.6g}" for v in row) + "\n")
        return out.getvalue().encode("utf-8")
