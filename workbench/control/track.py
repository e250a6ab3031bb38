"""The path a rider follows: a distance-sampled polyline with projection of the rider's position
onto it (distance along, lateral offset, heading and curvature there), as used by the path
followers of ``workbench.control.controllers`` and ``workbench.control.turn_follower``."""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.errors import ModelError
from ..course.course import densified, line_smoothing, smoothed_line
from .track_search import nearest_segment


@dataclass
class TrackPoint:
    """The projection of a point onto a path: distance along it, lateral offset (positive to
    the left of the path), the path's heading (rad from +x, counter-clockwise, interpolated
    along the path: a polyline's segment headings step at every vertex) and curvature."""

    distance: float
    lateral_offset: float
    heading: float
    curvature: float


TRACK_SMOOTHING_M = 2.0
"""Standard deviation (m of distance) of the Gaussian smoothing of an exact (synthetic)
track's x, y before its heading and curvature are taken (``workbench.course.course.smoothed_line``);
a measured track is smoothed as a course's heading is (``workbench.course.course.line_smoothing``)."""


class Track:
    """A path as a polyline (x, y; heading; curvature; distance) with fast projection.

    ``path`` is any object with arrays ``distance``, ``x``, ``y``, ``heading`` and
    ``curvature`` (a ``workbench.course.course.Course``); ``origin`` is subtracted from x, y so the
    track lives in the plant's world frame. With five points or more the heading and
    curvature are taken from the polyline itself, smoothed ``smoothing_m`` (by default
    ``TRACK_SMOOTHING_M`` for a synthetic path, whose line is kept as it is, and
    ``workbench.course.course.line_smoothing`` for a measured one, whose line is smoothed as much,
    as its road surface is), so that they describe the line the lateral offset is measured
    from; the polyline is first resampled every metre (``workbench.course.course.densified``).
    """

    def __init__(self, path: Any, origin: ArrayLike = (0.0, 0.0), *,
                 smoothing_m: float | None = None) -> None:
        try:
            arrays = [np.asarray(getattr(path, name), dtype=float)
                      for name in ("distance", "x", "y", "heading", "curvature")]
        except AttributeError as error:
            raise ModelError("a path needs arrays distance, x, y, heading and curvature",
                             field="path", value=type(path).__name__) from error
        self.distance, x, y, self.heading, self.curvature = arrays
        if self.distance.size < 2:
            raise ModelError("a path needs at least two points", field="path",
                             value=self.distance.size)
        origin = np.asarray(origin, dtype=float)
        self.x, self.y = x - origin[0], y - origin[1]
        synthetic = bool(getattr(path, "synthetic", True))
        if smoothing_m is None:
            smoothing_m = TRACK_SMOOTHING_M if synthetic else line_smoothing(path)
        if self.distance.size >= 5 and smoothing_m > 0.0:
            self.distance, x_d, y_d = densified(self.distance, self.x, self.y)
            x_s, y_s, self.heading, self.curvature = smoothed_line(
                self.distance, x_d, y_d, smoothing_m)
            self.x, self.y = (x_d, y_d) if synthetic else (x_s, y_s)
        self.segment = np.stack([np.diff(self.x), np.diff(self.y)], axis=1)
        self.segment_length2 = np.maximum(np.sum(self.segment**2, axis=1), 1e-18)
        self.length = float(self.distance[-1])
        self.last_segment = 0
        """The segment of the last answer, where ``project``'s search starts."""
        # The local search's arrays (see ``project``) and the interpolation's as floats.
        self._segment_x = np.ascontiguousarray(self.segment[:, 0])
        self._segment_y = np.ascontiguousarray(self.segment[:, 1])
        self._segments = self.segment.tolist()
        self._length2 = self.segment_length2.tolist()
        self._distances = self.distance.tolist()
        self._headings = self.heading.tolist()
        self._curvatures = self.curvature.tolist()
        self._folds = _folds(self.x, self.y, self.segment_length2)

    def _local(self, x: float, y: float) -> tuple[int, float, float, float] | None:
        """The nearest segment among those within ``LOCAL_REACH`` + ``LOCAL_SPAN`` of the
        last answer, with the window search's arithmetic (compiled: ``track_search``), or
        None where the window search must decide.

        The first smallest distance of the span is the window's answer whenever it lies at
        least ``LOCAL_REACH`` segments inside the span, the point is within
        ``LOCAL_DISTANCE_M`` of the line, and the track never comes back within
        ``FOLD_DISTANCE_M`` of itself ``LOCAL_REACH`` or more segments further on (checked
        once, ``_folds``): any other segment as near would be that near to this one. The
        span must also lie inside the window, away from its ends (``project``)."""
        if self._folds:
            return None
        n = len(self._length2)
        lo, hi = max(self.last_segment - 20, 0), min(self.last_segment + 40, n)
        first = max(self.last_segment - LOCAL_REACH - LOCAL_SPAN, lo)
        last = min(self.last_segment + LOCAL_REACH + LOCAL_SPAN, hi - 1)
        best, k, t, rel_x, rel_y = nearest_segment(
            x, y, self.x, self.y, self._segment_x, self._segment_y, self.segment_length2,
            first, last)
        found = (k, t, rel_x, rel_y)
        inside_first = k - first >= LOCAL_REACH or first == 0
        inside_last = last - k >= LOCAL_REACH or last == n - 1
        if not (inside_first and inside_last) or best > LOCAL_DISTANCE_M**2:
            return None
        if (first == lo and lo > 0) or (last == hi - 1 and hi < n):
            return None
        return found

    def project(self, x: float, y: float) -> TrackPoint:
        """Nearest point of the polyline to (x, y), searching near the last answer first
        (the same answer, to the bit, by a compiled local search where that is
        exact: see ``_local``)."""
        local = self._local(x, y)
        if local is not None:
            i, fraction, rel_x, rel_y = local
            self.last_segment = i
            seg_x, seg_y = self._segments[i]
            lateral = (seg_x * rel_y - seg_y * rel_x) / math.sqrt(self._length2[i])
            distances = self._distances
            distance = distances[i] + fraction * (distances[i + 1] - distances[i])
            return TrackPoint(distance=distance, lateral_offset=lateral,
                              heading=interp_floats(distances, self._headings, distance),
                              curvature=interp_floats(distances, self._curvatures, distance))
        n = self.segment.shape[0]
        lo, hi = max(self.last_segment - 20, 0), min(self.last_segment + 40, n)
        for start, stop in ((lo, hi), (0, n)):
            seg = self.segment[start:stop]
            rel_x = x - self.x[start:stop]
            rel_y = y - self.y[start:stop]
            t = np.clip((rel_x * seg[:, 0] + rel_y * seg[:, 1])
                        / self.segment_length2[start:stop], 0.0, 1.0)
            d2 = (rel_x - t * seg[:, 0]) ** 2 + (rel_y - t * seg[:, 1]) ** 2
            k = int(np.argmin(d2))
            inside = start < k + start < stop - 1 or (start, stop) == (0, n) or \
                (k + start in (0, n - 1))
            if inside:
                break
        i = k + start
        self.last_segment = i
        fraction = float(t[k])
        seg_x, seg_y = self.segment[i]
        lateral = (seg_x * rel_y[k] - seg_y * rel_x[k]) / math.sqrt(self.segment_length2[i])
        distance = float(self.distance[i] + fraction * (self.distance[i + 1]
                                                        - self.distance[i]))
        return TrackPoint(distance=distance, lateral_offset=float(lateral),
                          heading=interp_floats(self._distances, self._headings, distance),
                          curvature=self.curvature_at(distance))

    def curvature_at(self, distance: float) -> float:
        """Path curvature (1/m, positive turning left) at a distance, held beyond the ends."""
        return interp_floats(self._distances, self._curvatures, float(distance))


def interp_floats(xp: list[float], fp: list[float], x: float) -> float:
    """``numpy.interp(x, xp, fp)`` for one x, in Python floats with numpy's own arithmetic
    (the same bits, at a fraction of its per-call cost): fp held beyond the ends, else
    with xp[j] <= x < xp[j + 1] the value fp[j] + slope (x - xp[j]), slope =
    (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]) (numpy's ``compiled_interp``), fp[j] where x
    is a node."""
    if x >= xp[-1]:
        return fp[-1]
    if x <= xp[0]:
        return fp[0]
    if math.isnan(x):
        return x
    j = bisect.bisect_right(xp, x) - 1
    if x == xp[j]:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    return slope * (x - xp[j]) + fp[j]


LOCAL_REACH = 6
"""Segments either side of the nearest one that ``Track.project``'s local search must see."""
LOCAL_SPAN = 3
"""Segments the nearest one may move from the last answer within one local search (a step
of the plant moves a few centimetres along segments of a metre)."""
LOCAL_DISTANCE_M = 0.5
"""Within this distance of the line (m) the local search of ``Track.project`` is exact."""
FOLD_DISTANCE_M = 1.0
"""A track whose points come within this distance (m) plus two segment lengths of
themselves, ``LOCAL_REACH`` to 62 points apart, folds:
``Track.project`` then always searches the whole window."""


def _folds(x: NDArray[np.float64], y: NDArray[np.float64],
           segment_length2: NDArray[np.float64]) -> bool:
    """Whether the polyline comes back near itself within a search window (see
    ``FOLD_DISTANCE_M``): vertices i, j with LOCAL_REACH <= j - i <= 62 closer than
    FOLD_DISTANCE_M + 2 max segment length (a bound on the segments' distance)."""
    reach = FOLD_DISTANCE_M + 2.0 * math.sqrt(float(np.max(segment_length2)))
    for gap in range(LOCAL_REACH, 63):
        if gap >= x.size:
            break
        if np.any((x[gap:] - x[:-gap]) ** 2 + (y[gap:] - y[:-gap]) ** 2 < reach**2):
            return True
    return False


def wrap_angle(angle: float) -> float:
    """The angle in (-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))
