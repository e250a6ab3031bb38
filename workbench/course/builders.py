"""Courses built from shapes rather than read from files: the 2 km test course of 30 m bends
and a straight line to hold."""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any

import numpy as np

from .course import Course


def straight_track(length: float, heading: float = 0.0) -> Any:
    """A straight path from the origin along ``heading`` (for holding a line without a
    course), as the arrays a ``Track`` needs."""
    d = np.linspace(0.0, length, max(int(length / 5.0), 1) + 1)
    return SimpleNamespace(distance=d, x=d * math.cos(heading), y=d * math.sin(heading),
                           heading=np.full_like(d, heading), curvature=np.zeros_like(d))


def bends_course(*, straight: float = 250.0, radius: float = 30.0, spacing: float = 1.0) -> Any:
    """A flat 2 km course with 30 m radius bends: straights joined by a 90 deg left bend, a
    180 deg right hairpin, a 90 deg left bend and an S (left-right), as a ``Course``.

    Built from arcs and straights sampled every ``spacing`` m; the course's heading smoothing
    rounds the curvature steps into short transitions.
    """
    points = [np.zeros(2)]
    heading = 0.0

    def go_straight(length: float) -> None:
        n = max(int(length / spacing), 1)
        start = points[-1]
        for k in range(1, n + 1):
            points.append(start + (k * length / n) * np.array([math.cos(heading),
                                                               math.sin(heading)]))

    def turn(angle: float) -> None:
        nonlocal heading
        sign = 1.0 if angle > 0 else -1.0
        centre = points[-1] + radius * np.array([-math.sin(heading), math.cos(heading)]) * sign
        n = max(int(abs(angle) * radius / spacing), 2)
        start_angle = heading - sign * math.pi / 2
        for k in range(1, n + 1):
            a = start_angle + sign * abs(angle) * k / n
            points.append(centre + radius * np.array([math.cos(a), math.sin(a)]))
        heading += angle

    go_straight(straight)
    turn(math.pi / 2)
    go_straight(straight)
    turn(-math.pi)
    go_straight(straight)
    turn(math.pi / 2)
    go_straight(straight * 0.6)
    turn(math.pi / 3)
    turn(-math.pi / 3)
    used = sum(np.hypot(*(b - a)) for a, b in zip(points, points[1:]))
    go_straight(max(2000.0 - used, 50.0))
    xy = np.array(points)
    return Course.from_points(xy[:, 0], xy[:, 1], np.zeros(len(xy)), name="bends 30 m",
                              spacing=spacing, synthetic=True)


def out_and_back_course(length_m: float, leg_m: float, spacing_m: float, *,
                        name: str = "out and back") -> Course:
    """A flat course of legs ``leg_m`` long heading east (+x) then west in turn, sampled
    every ``spacing_m``: with 40 km, 5 km legs and a steady wind, the windy 40 km assumed
    for Atkinson et al. (2007)'s windy case (docs/pacing.md)."""
    d = np.arange(0.0, length_m + 1.0, spacing_m)
    last_leg = math.ceil(length_m / leg_m) - 1
    east = (np.minimum(d // leg_m, last_leg) % 2) == 0
    heading = np.where(east, 0.0, np.pi)
    x = np.concatenate([[0.0], np.cumsum(np.diff(d) * np.cos(heading[1:]))])
    zeros = np.zeros_like(d)
    return Course(name, d, x, zeros.copy(), zeros.copy(), zeros.copy(), heading,
                  zeros.copy(), synthetic=True)
