"""A course's road surface and the wheels' contacts on it, compiled (numba), for the road
rig's compiled step (``control.rig_kernel``).

``road_surface.CourseRoad``'s height and slope at a world point, operation for operation:
the nearest segment of its polyline by the window search about the last answer (50
segments back, 50 on; the whole course when the nearest lies on the window's edge), the
height z_k + t (z_(k+1) - z_k) - z_0 along it and the slope G_k (S_k / |S_k|) resolved onto
x and y; and a wheel's knife-edge contact on that surface as ``contact_readouts.
PlantContacts`` finds it (the rim point p = c - r u, u = unit(n - (n.a) a), lowest along the
normal n = unit(-dz/dx, -dz/dy, 1) found at the point by ``contact.CONTACT_ITERATIONS``
fixed-point steps; f = unit(a x n), l = n x f, the material velocity v_c + w x (p - c), the
camber asin(a . n), the penetration (z_road(p) - p_z) n_z; Meijaard 2007 §3 on a curved
road), into a row of ``contact_kernel``'s columns. The road's search start is one entry of
``state`` (``LAST``), advanced by every call as ``CourseRoad``'s own is.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core.kernel_cache import njit
from .contact import CONTACT_ITERATIONS
from .contact_kernel import fill_contact_row

LAST = 0
"""The entry of the ``state`` array holding the window search's start."""
WINDOW = 50
"""Segments the window search looks back from the last answer (and on past it, plus one)."""
X, Y, SEGMENT_X, SEGMENT_Y, LENGTH2, Z, GRADIENT, OFFSET, BLOCK_X, BLOCK_Y, BLOCK_RADIUS = (
    range(11))
"""Rows of the road array (``road_array``): the polyline's points, its segments, their
squared lengths, the heights and the segments' gradients (the last three rows one shorter
but for Z), the offset (x0, y0, z0), and per block of ``BLOCK`` segments the centre and
radius of a circle holding them."""
BLOCK = 8
"""Segments a block of the search's bound holds."""
SKIP_MARGIN = 1e-9
"""m^2 (and relative) by which a block's lower bound on the squared distance must exceed
the best found for the search to skip it: far above the rounding of either (1e-12 m^2 on
a course of 100 km), so that no segment that could tie or win is skipped."""


def road_array(road: Any) -> NDArray[np.float64]:
    """A ``CourseRoad``'s polyline as the rows of ``course_nearest`` and friends (the
    segment rows padded by one), its offset (x0, y0, z0), and its blocks' bounding circles
    (block b: segments b ``BLOCK`` on, centre the mean of their end points, radius the
    largest distance from it to one, 1e-9 m more)."""
    n = road.x.size
    rows = np.zeros((11, n))
    rows[X], rows[Y], rows[Z] = road.x, road.y, road.z
    rows[SEGMENT_X, :n - 1], rows[SEGMENT_Y, :n - 1] = road.segment[:, 0], road.segment[:, 1]
    rows[LENGTH2, :n - 1], rows[GRADIENT, :n - 1] = road.segment_length2, road.gradient
    rows[OFFSET, :3] = road.offset
    # Block b's end points: b BLOCK ... b BLOCK + BLOCK (the last block's repeated).
    blocks = -(-(n - 1) // BLOCK)
    ends = np.minimum(np.arange(blocks)[:, None] * BLOCK + np.arange(BLOCK + 1), n - 1)
    xs, ys = road.x[ends], road.y[ends]
    cx, cy = xs.mean(axis=1), ys.mean(axis=1)
    rows[BLOCK_X, :blocks], rows[BLOCK_Y, :blocks] = cx, cy
    rows[BLOCK_RADIUS, :blocks] = np.hypot(xs - cx[:, None], ys - cy[:, None]).max(axis=1) + 1e-9
    return rows


@njit(cache=True)
def _distance2(px: float, py: float, road: NDArray[np.float64], i: int
               ) -> tuple[float, float]:
    """The squared distance from (px, py) to segment i and its t (``CourseRoad._nearest``'s
    arithmetic)."""
    rel_x, rel_y = px - road[X, i], py - road[Y, i]
    seg_x, seg_y = road[SEGMENT_X, i], road[SEGMENT_Y, i]
    t = (rel_x * seg_x + rel_y * seg_y) / road[LENGTH2, i]
    t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
    gap_x, gap_y = rel_x - t * seg_x, rel_y - t * seg_y
    return gap_x * gap_x + gap_y * gap_y, t


@njit(cache=True)
def _best(px: float, py: float, road: NDArray[np.float64], first: int, last: int,
          seed: int) -> tuple[int, float]:
    """The first nearest segment of ``first`` to ``last`` (exclusive) and its t: the
    smallest index of the least squared distance, as a scan in order finds it. The scan
    starts from the distance of segment ``seed`` (in the range; where it is finite) and
    skips every whole block whose bounding circle lies farther than the best so far by
    ``SKIP_MARGIN``: none of its segments can tie or win."""
    best, found, found_t = np.inf, first, 0.0
    d2, t = _distance2(px, py, road, seed)
    if d2 < np.inf:
        best, found, found_t = d2, seed, t
    i = first
    while i < last:
        if i % BLOCK == 0 and i + BLOCK <= last:
            b = i // BLOCK
            dx, dy = px - road[BLOCK_X, b], py - road[BLOCK_Y, b]
            gap = math.sqrt(dx * dx + dy * dy) - road[BLOCK_RADIUS, b]
            if gap > 0.0 and gap * gap > best * (1.0 + SKIP_MARGIN) + SKIP_MARGIN:
                i += BLOCK
                continue
        d2, t = _distance2(px, py, road, i)
        if d2 < best or (d2 == best and i < found):
            best, found, found_t = d2, i, t
        i += 1
    return found, found_t


@njit(cache=True)
def course_nearest(x: float, y: float, road: NDArray[np.float64],
                   state: NDArray[np.float64]) -> tuple[int, float]:
    """``CourseRoad._nearest``: the nearest segment to world (x, y) and the fraction along
    it; the search starts at ``state[LAST]`` and leaves its answer there."""
    px, py = x + road[OFFSET, 0], y + road[OFFSET, 1]
    count = road.shape[1] - 1
    last = int(state[LAST])
    lo, hi = max(last - WINDOW, 0), min(last + WINDOW + 1, count)
    k, t = _best(px, py, road, lo, hi, min(max(last, lo), hi - 1))
    inside = (k > lo or lo == 0) and (k < hi - 1 or hi == count)
    if not inside:
        k, t = _best(px, py, road, 0, count, k)
    state[LAST] = k
    return k, t


@njit(cache=True)
def course_height(x: float, y: float, road: NDArray[np.float64],
                  state: NDArray[np.float64]) -> float:
    """``CourseRoad.height``."""
    k, t = course_nearest(x, y, road, state)
    return road[Z, k] + t * (road[Z, k + 1] - road[Z, k]) - road[OFFSET, 2]


@njit(cache=True)
def course_slope(x: float, y: float, road: NDArray[np.float64],
                 state: NDArray[np.float64]) -> tuple[float, float]:
    """``CourseRoad.slope``: (dz/dx, dz/dy)."""
    k, _ = course_nearest(x, y, road, state)
    length = math.sqrt(road[LENGTH2, k])
    gradient = road[GRADIENT, k]
    return gradient * (road[SEGMENT_X, k] / length), gradient * (road[SEGMENT_Y, k] / length)


@njit(cache=True)
def _normal_at(x: float, y: float, road: NDArray[np.float64], state: NDArray[np.float64]
               ) -> tuple[float, float, float]:
    sx, sy = course_slope(x, y, road, state)
    norm = math.sqrt(sx * sx + sy * sy + 1.0)
    return -sx / norm, -sy / norm, 1.0 / norm


@njit(cache=True)
def course_contact(pose: NDArray[np.float64], twist: NDArray[np.float64], radius: float,
                   road: NDArray[np.float64], state: NDArray[np.float64],
                   row: NDArray[np.float64]) -> None:
    """One wheel's contact row on the course (module docstring): ``pose`` the wheel node's
    4 x 4 world pose (axis a its second column, centre c its origin), ``twist`` its (w, v_c)
    in world axes."""
    ax, ay, az = pose[0, 1], pose[1, 1], pose[2, 1]
    cx, cy, cz = pose[0, 3], pose[1, 3], pose[2, 3]
    nx, ny, nz = _normal_at(cx, cy, road, state)
    for _ in range(CONTACT_ITERATIONS + 1):
        dot = nx * ax + ny * ay + nz * az
        wx, wy, wz = nx - dot * ax, ny - dot * ay, nz - dot * az
        scale = radius / math.sqrt(wx * wx + wy * wy + wz * wz)
        px, py, pz = cx - scale * wx, cy - scale * wy, cz - scale * wz
        if _ < CONTACT_ITERATIONS:
            nx, ny, nz = _normal_at(px, py, road, state)
    ox, oy, oz, vx, vy, vz = twist[0], twist[1], twist[2], twist[3], twist[4], twist[5]
    fill_contact_row(row, px, py, pz, nx, ny, nz, ax, ay, az, ox, oy, oz, vx, vy, vz,
                     cx, cy, cz, course_height(px, py, road, state))
