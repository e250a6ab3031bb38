"""Road surfaces under the plant: anything with ``height(x, y)`` and ``slope(x, y)``.

Heights are in metres along world z (up) at a world point (x forward/east, y left/north);
``slope`` returns (dz/dx, dz/dy). The outward unit normal is (-dz/dx, -dz/dy, 1) normalised.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from ..core.errors import ModelError
from ..course.course import densified, line_smoothing, smoothed_line


class RoadSurface(Protocol):
    """What the plant needs of a road: height and slope at a world point."""

    def height(self, x: float, y: float) -> float: ...

    def slope(self, x: float, y: float) -> tuple[float, float]: ...


@dataclass(frozen=True)
class FlatRoad:
    """The plane z = ``elevation``."""

    elevation: float = 0.0

    def height(self, x: float, y: float) -> float:
        return self.elevation

    def slope(self, x: float, y: float) -> tuple[float, float]:
        return 0.0, 0.0


@dataclass(frozen=True)
class SineRoad:
    """A corrugated road z = A sin(2 pi x / L + phase) (paper §3.3: a sine function drives the
    wheels' vertical oscillation standing in for the road and tyre compliance).

    ``amplitude`` A and ``wavelength`` L in metres, along world x.
    """

    amplitude: float = 0.005
    wavelength: float = 2.0
    phase: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.amplitude) and self.amplitude >= 0.0):
            raise ModelError("must be a finite non-negative length in m", field="amplitude",
                             value=self.amplitude)
        if not (math.isfinite(self.wavelength) and self.wavelength > 0.0):
            raise ModelError("must be a finite positive length in m", field="wavelength",
                             value=self.wavelength)

    def height(self, x: float, y: float) -> float:
        return self.amplitude * math.sin(2.0 * math.pi * x / self.wavelength + self.phase)

    def slope(self, x: float, y: float) -> tuple[float, float]:
        k = 2.0 * math.pi / self.wavelength
        return self.amplitude * k * math.cos(k * x + self.phase), 0.0


class CourseRoad:
    """The height profile of a course as a road surface.

    The course (``workbench.course.course.Course`` or anything with arrays ``distance``, ``x``, ``y``,
    ``z``) is a polyline in a local metric frame, a measured course's smoothed as the path
    follower's line is (``workbench.course.course.line_smoothing``). The height at a world point is the course
    height at the nearest point of the polyline (the road is level across its width), linearly
    interpolated along distance; the slope is the gradient dz/ds along the local direction of
    travel, resolved onto x and y. The course point at ``origin_distance`` (m along the
    course) is placed at the world origin; ``start_heading`` is the course's direction there.
    """

    def __init__(self, course: Any, origin_distance: float = 0.0) -> None:
        try:
            self.distance = np.asarray(course.distance, dtype=float)
            self.x = np.asarray(course.x, dtype=float)
            self.y = np.asarray(course.y, dtype=float)
            self.z = np.asarray(course.z, dtype=float)
        except AttributeError as error:
            raise ModelError("a course road needs arrays distance, x, y and z",
                             field="course", value=type(course).__name__) from error
        if self.distance.size < 2 or not np.all(np.isfinite(self.z)):
            raise ModelError("a course road needs at least two finite points", field="course")
        start = int(np.searchsorted(self.distance, origin_distance).clip(
            0, self.distance.size - 2))
        self.offset = np.array([self.x[start], self.y[start], self.z[start]])
        self.start_heading = math.atan2(self.y[start + 1] - self.y[start],
                                        self.x[start + 1] - self.x[start])
        """Direction of travel (rad from +x, counter-clockwise) at the origin point."""
        smoothing = line_smoothing(course)
        if self.distance.size >= 5:
            # The line the path follower rides (``workbench.control.controllers.Track``: resampled
            # every metre, a measured line smoothed), about the same raw origin: off a raw GPS
            # line's corner the nearest point jumps along the course, and on a slope the
            # height under the wheel with it.
            dense, self.x, self.y = densified(self.distance, self.x, self.y)
            self.z = np.interp(dense, self.distance, self.z)
            self.distance = dense
            if smoothing > 0.0:
                self.x, self.y, _, _ = smoothed_line(self.distance, self.x, self.y,
                                                     smoothing)
        self.segment = np.diff(np.stack([self.x, self.y], axis=1), axis=0)
        self.segment_length2 = np.maximum(np.sum(self.segment**2, axis=1), 1e-18)
        self.gradient = np.diff(self.z) / np.maximum(np.diff(self.distance), 1e-9)
        self.last_segment = 0
        """The segment of the last answer, where the nearest-point search starts."""

    def _nearest(self, x: float, y: float) -> tuple[int, float]:
        """Index of the nearest segment to world (x, y) and the fraction along it. Searches a
        window around the last answer first (a rider moves little between calls) and the
        whole course when the best segment lies on the window's edge."""
        px, py = x + self.offset[0], y + self.offset[1]
        count = self.segment.shape[0]
        lo, hi = max(self.last_segment - 50, 0), min(self.last_segment + 51, count)
        for first, last in ((lo, hi), (0, count)):
            seg = self.segment[first:last]
            rel_x = px - self.x[first:last]
            rel_y = py - self.y[first:last]
            t = np.clip((rel_x * seg[:, 0] + rel_y * seg[:, 1])
                        / self.segment_length2[first:last], 0.0, 1.0)
            k = int(np.argmin((rel_x - t * seg[:, 0]) ** 2 + (rel_y - t * seg[:, 1]) ** 2))
            inside = (k > 0 or first == 0) and (k < last - first - 1 or last == count)
            if inside or (first, last) == (0, count):
                self.last_segment = first + k
                return self.last_segment, float(t[k])
        raise AssertionError("unreachable: the whole-course search always answers")

    def height(self, x: float, y: float) -> float:
        k, t = self._nearest(x, y)
        return float(self.z[k] + t * (self.z[k + 1] - self.z[k]) - self.offset[2])

    def slope(self, x: float, y: float) -> tuple[float, float]:
        k, _ = self._nearest(x, y)
        direction = self.segment[k] / math.sqrt(self.segment_length2[k])
        return (float(self.gradient[k] * direction[0]), float(self.gradient[k] * direction[1]))


def road_normal(road: RoadSurface, x: float, y: float) -> np.ndarray:
    """Unit outward normal of the road at (x, y): (-dz/dx, -dz/dy, 1) / |...|."""
    sx, sy = road.slope(x, y)
    norm = math.sqrt(sx * sx + sy * sy + 1.0)
    return np.array([-sx / norm, -sy / norm, 1.0 / norm])
