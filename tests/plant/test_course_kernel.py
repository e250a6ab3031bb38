"""The compiled course road (``plant.course_kernel``, the road rig's kernel and the plant's
contacts search it a dozen times a step) against its Python original ``CourseRoad``: the
nearest-segment search skips whole blocks of segments by a bound on their distance, and
must still find the same segment (the first of the least distance, from the same window
about the last answer, the whole course when it lies on the window's edge), so the same
height, slope and search start to the bit."""

from __future__ import annotations

import numpy as np

from workbench.core.paths import COURSES_DIR
from workbench.course.course_files import read_course
from workbench.plant.course_kernel import course_height, course_slope, road_array
from workbench.plant.road_surface import CourseRoad


def test_block_search_finds_courseroads_segment_to_the_bit() -> None:
    """3000 points about the 2.2 km loop of the validation table (``loop_with_bends.gpx``,
    bends and 3.4 m of height), from 5 cm to 300 m off the road, each searched from a
    random start (so also the whole-course search) or one within 40 segments: the compiled height, slope and search
    start equal ``CourseRoad.height``, ``slope`` and ``last_segment``."""
    road = CourseRoad(read_course(COURSES_DIR / "loop_with_bends.gpx"))
    rows = road_array(road)
    rng = np.random.default_rng(12)
    count = road.segment.shape[0]
    far = 0
    for _ in range(3000):
        k = int(rng.integers(0, count))
        spread = float(rng.choice([0.05, 3.0, 30.0, 300.0]))
        x = float(road.x[k] - road.offset[0] + spread * rng.standard_normal())
        y = float(road.y[k] - road.offset[1] + spread * rng.standard_normal())
        start = int(rng.integers(0, count)) if rng.random() < 0.5 else int(
            np.clip(k + rng.integers(-40, 41), 0, count - 1))
        state = np.array([float(start)])
        road.last_segment = start
        assert course_height(x, y, rows, state) == road.height(x, y)
        assert state[0] == road.last_segment
        assert course_slope(x, y, rows, state) == road.slope(x, y)
        assert state[0] == road.last_segment
        far += abs(road.last_segment - start) > 50
    assert far > 500  # most searches left their window: the whole course was searched
