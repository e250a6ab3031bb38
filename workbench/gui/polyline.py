"""Fewer points for a drawn road: the Douglas-Peucker simplification of a 3D centre line.

A course is resampled every few metres (806 points for the default 2.5 miles, 2001 for a
10 km straight), and drawing every point made the time trial's ribbon a 46 KB message. The
drawing needs a point only where the road bends or changes grade: Douglas and Peucker
(Canadian Cartographer 10(2), 1973) keep the two ends, then recursively the point farthest
from the chord between kept points until every dropped point is within tolerance. Here the
distance is split into a horizontal and a vertical part with their own tolerances, since a
ribbon drawn 5 mm below the road must follow its height much more closely than its line.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

HORIZONTAL_TOLERANCE = 0.05
"""Largest horizontal distance (m) of a dropped course point from the drawn centre line."""

VERTICAL_TOLERANCE = 0.005
"""Largest height difference (m) of a dropped course point from the drawn centre line: the
depth the course ribbon is drawn below the road (``workbench.gui.scene.COURSE_BELOW``), so
the drawn ribbon never rises above the road the tyres ride."""


def chord_deviations(points: NDArray[np.float64], first: int, last: int
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Horizontal and vertical distances (m) of ``points[first + 1:last]`` from the chord
    ``points[first]`` -> ``points[last]``, each measured at its horizontal projection onto
    the chord (parameter clipped to the chord): |p_xy - c_xy(t)| and |p_z - c_z(t)|, with
    c(t) = a + t (b - a), t = (p - a)_xy . (b - a)_xy / |b - a|_xy^2."""
    a, b = points[first], points[last]
    inner = points[first + 1:last]
    chord = b - a
    length_sq = float(chord[0] ** 2 + chord[1] ** 2)
    if length_sq > 0.0:
        t = np.clip(((inner[:, 0] - a[0]) * chord[0] + (inner[:, 1] - a[1]) * chord[1])
                    / length_sq, 0.0, 1.0)
    else:
        t = np.zeros(len(inner))
    on_chord = a + t[:, None] * chord
    horizontal = np.hypot(inner[:, 0] - on_chord[:, 0], inner[:, 1] - on_chord[:, 1])
    return horizontal, np.abs(inner[:, 2] - on_chord[:, 2])


def simplified_indices(points: NDArray[np.float64], *,
                       horizontal: float = HORIZONTAL_TOLERANCE,
                       vertical: float = VERTICAL_TOLERANCE) -> NDArray[np.intp]:
    """Indices (ascending, first and last included) of the points of the polyline
    ``points`` (N x 3, m) to keep so that every dropped point is within ``horizontal`` and
    ``vertical`` metres of the chord between its kept neighbours (Douglas-Peucker 1973)."""
    count = len(points)
    if count <= 2:
        return np.arange(count)
    keep = np.zeros(count, dtype=bool)
    keep[0] = keep[-1] = True
    spans = [(0, count - 1)]
    while spans:
        first, last = spans.pop()
        if last - first < 2:
            continue
        across, height = chord_deviations(points, first, last)
        excess = np.maximum(across / horizontal, height / vertical)
        worst = int(np.argmax(excess))
        if excess[worst] > 1.0:
            split = first + 1 + worst
            keep[split] = True
            spans.extend(((first, split), (split, last)))
    return np.flatnonzero(keep)
