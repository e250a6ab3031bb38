"""The course ribbon is drawn from the course points the drawing needs (issue 13: the time
trial's ribbon, every point of the default course, was a 46 KB message, near the 50 KiB a
frame may take): the Douglas-Peucker simplification (Douglas and Peucker 1973) keeps every
dropped point within 5 cm across and 5 mm in height of the drawn centre line, so the ribbon,
drawn 5 mm below the road, never rises above it."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.core.paths import COURSES_DIR
from workbench.course.course_files import read_course
from workbench.gui.polyline import (HORIZONTAL_TOLERANCE, VERTICAL_TOLERANCE,
                                    simplified_indices)
from workbench.gui.scene import COURSE_BELOW, ribbon_mesh


def deviations_from_kept(points: np.ndarray, kept: np.ndarray) -> tuple[float, float]:
    """Largest horizontal and vertical distance (m) of any point from the polyline through
    ``points[kept]``, each point measured against the kept segment that spans it, at its
    horizontal projection on that segment."""
    across, height = 0.0, 0.0
    for first, last in zip(kept[:-1], kept[1:]):
        a, b = points[first], points[last]
        for p in points[first:last + 1]:
            chord = b - a
            length_sq = chord[0] ** 2 + chord[1] ** 2
            t = 0.0 if length_sq == 0 else float(np.clip(np.dot((p - a)[:2], chord[:2])
                                                          / length_sq, 0.0, 1.0))
            c = a + t * chord
            across = max(across, float(np.hypot(*(p - c)[:2])))
            height = max(height, float(abs(p[2] - c[2])))
    return across, height


@pytest.mark.parametrize("course_file", sorted(COURSES_DIR.iterdir()), ids=lambda p: p.name)
def test_every_course_point_is_within_tolerance_of_the_drawn_line(course_file):
    course = read_course(course_file)
    points = np.stack([course.x, course.y, course.z], axis=1)
    kept = simplified_indices(points)
    assert kept[0] == 0 and kept[-1] == len(points) - 1 and np.all(np.diff(kept) > 0)
    across, height = deviations_from_kept(points, kept)
    assert across <= HORIZONTAL_TOLERANCE * (1 + 1e-9)
    assert height <= VERTICAL_TOLERANCE * (1 + 1e-9)
    assert len(kept) < 0.75 * len(points)  # it does drop points


def test_a_straight_road_is_two_points_and_a_bump_is_kept():
    s = np.linspace(0.0, 1000.0, 201)
    straight = np.stack([s, 0.5 * s, 0.03 * s], axis=1)  # a 3 % straight climb
    assert list(simplified_indices(straight)) == [0, 200]
    bumped = straight.copy()
    bumped[120, 2] += 0.006  # one point 6 mm up: beyond the 5 mm tolerance
    assert list(simplified_indices(bumped)) == [0, 119, 120, 121, 200]
    bumped[120, 2] -= 0.002  # 4 mm: within it
    assert list(simplified_indices(bumped)) == [0, 200]
    circle = np.stack([20 * np.cos(s / 200), 20 * np.sin(s / 200), 0 * s], axis=1)
    kept = simplified_indices(circle)  # a 20 m radius: chords of at most sqrt(8 R 0.05) m
    steps = np.hypot(*np.diff(circle[kept], axis=0)[:, :2].T)
    assert steps.max() <= np.sqrt(8 * 20 * HORIZONTAL_TOLERANCE) + 1e-9


def test_the_default_courses_ribbon_is_a_small_message_below_the_road():
    """The GLB viser sends for the default course's ribbon, before 46 KB (806 points)."""
    course = read_course(COURSES_DIR / "undulating_2_5_mile.csv")
    full = np.stack([course.x - course.x[0], course.y - course.y[0],
                     course.z - course.z[0]], axis=1)
    drawn = full - [0.0, 0.0, COURSE_BELOW]
    kept = simplified_indices(drawn)
    rgba = np.full((len(kept), 4), 200, dtype=np.uint8)
    glb = ribbon_mesh(drawn[kept], course.heading[kept], rgba).export(file_type="glb")
    assert len(glb) < 30_000
    # Below the road at every course point: the drawn line at each point's distance along it.
    drawn_z = np.interp(course.distance, course.distance[kept], drawn[kept, 2])
    assert np.all(drawn_z <= full[:, 2] + 1e-12)
    assert np.all(drawn_z >= full[:, 2] - 2 * COURSE_BELOW - 1e-12)
