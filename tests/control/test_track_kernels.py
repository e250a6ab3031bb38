"""The compiled and float versions of the track's lookups give numpy's answers (issue 12:
the road rig's speed work keeps the physics bit for bit where it can)."""

import math

import numpy as np

from workbench.control.track import interp_floats
from workbench.control.track_search import nearest_segment
from workbench.control.turn_blend import blend_responses


def test_interp_floats_is_numpy_interp_to_the_bit():
    """numpy.interp's own arithmetic: equal bits at random points, at the nodes and beyond
    both ends."""
    rng = np.random.default_rng(1)
    for n in (2, 7, 400):
        xp = np.cumsum(rng.uniform(0.01, 2.0, n))
        fp = rng.normal(size=n)
        xs = np.concatenate([rng.uniform(xp[0] - 1.0, xp[-1] + 1.0, 3000), xp])
        ours = np.array([interp_floats(xp.tolist(), fp.tolist(), x) for x in xs.tolist()])
        assert np.array_equal(ours, np.interp(xs, xp, fp))


def test_nearest_segment_is_the_python_search_to_the_bit():
    """The first smallest squared distance of the span, with t clamped to [0, 1], as the
    window search computes it (a wavy polyline, points off it on both sides)."""
    rng = np.random.default_rng(2)
    s = np.linspace(0.0, 60.0, 61)
    xs, ys = s.copy(), np.sin(s / 5.0)
    seg_x, seg_y = np.diff(xs), np.diff(ys)
    length2 = seg_x**2 + seg_y**2
    for _ in range(200):
        x, y = rng.uniform(5.0, 55.0), rng.uniform(-2.0, 2.0)
        first, last = 3, 55
        best, expected = math.inf, None
        for i in range(first, last + 1):
            rel_x, rel_y = x - xs[i], y - ys[i]
            t = min(max((rel_x * seg_x[i] + rel_y * seg_y[i]) / length2[i], 0.0), 1.0)
            d2 = (rel_x - t * seg_x[i]) ** 2 + (rel_y - t * seg_y[i]) ** 2
            if d2 < best:
                best, expected = d2, (float(d2), i, float(t), float(rel_x), float(rel_y))
        got = nearest_segment(x, y, xs, ys, seg_x, seg_y, length2, first, last)
        assert got[1:] == expected[1:]
        assert abs(got[0] - expected[0]) <= 1e-15 * max(expected[0], 1e-300)


def test_blend_responses_are_the_stacked_products():
    """r_d = h_d . (x, e, w(s + v t)) against numpy's product and interpolation, to 1e-13
    relative (the sum's order differs from BLAS's)."""
    rng = np.random.default_rng(3)
    track_s = np.cumsum(rng.uniform(0.1, 1.5, 300))
    track_k = rng.normal(size=300) * 0.03
    times = np.arange(0.0, 1.5001, 0.02)
    for speed in (-2.0, 0.0, 4.0, 15.0):  # backwards too: the walk restarts from 0
        for distance in (-3.0, 10.0, float(track_s[-1]) - 5.0):
            stack = rng.normal(size=(4, 17 + 3 + times.size))
            state = rng.normal(size=17)
            ours = blend_responses(stack, state, 0.1, -0.2, 0.3, distance, speed, times,
                                   track_s, track_k)
            z = np.concatenate((state, (0.1, -0.2, 0.3),
                                np.interp(distance + speed * times, track_s, track_k)))
            np.testing.assert_allclose(ours, stack @ z, rtol=1e-13, atol=1e-13)
