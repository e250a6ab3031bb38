"""Knife-edge wheel contact geometry on a road surface.

A wheel is the rim circle of radius r about its centre c in the plane normal to its spin axis
a. Its contact point with a road of outward normal n is the rim point lowest along n:

    p = c - r u,   u = (n - (n.a) a) / |n - (n.a) a|

(the standard knife-edge contact, e.g. Meijaard 2007 §3 for flat ground). On a curved road n
is taken at the contact point itself, found by fixed-point iteration from the point below the
centre. The wheel's forward direction is f = a x n / |a x n| and its lateral direction
l = n x f; its camber is asin(a . n), positive when the wheel leans to the right (as roll).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from .road_surface import FlatRoad, RoadSurface, road_normal

UP = np.array([0.0, 0.0, 1.0])
CONTACT_ITERATIONS = 3
"""Fixed-point iterations of the contact point on a curved road (``contact_point``)."""


@dataclass(frozen=True)
class WheelContact:
    """Where and how one wheel touches the road, in world axes (SI units).

    ``contact_velocity`` is the velocity of the wheel's material point at the contact (zero when
    rolling without slip); ``spin_rate`` the wheel's absolute angular velocity about its axis
    (rad/s, positive rolling forward); ``penetration`` the depth of the contact point below the
    road along the normal (positive in the road); ``body`` the wheel body's name;
    ``angular_velocity`` the wheel's (rad/s, world axes).
    """

    wheel: str
    point: NDArray[np.float64]
    normal: NDArray[np.float64]
    forward: NDArray[np.float64]
    lateral: NDArray[np.float64]
    contact_velocity: NDArray[np.float64]
    spin_rate: float
    camber: float
    penetration: float
    body: str
    angular_velocity: NDArray[np.float64]


class ContactValues(NamedTuple):
    """A ``WheelContact``'s values as Python floats (3-vectors as tuples), for the per-step
    readers (the tyre load, the status check), which pay numpy's per-call cost on 3-element
    arrays otherwise; ``BicyclePlant.wheel_contact_values`` caches them per state."""

    wheel: str
    point: tuple[float, float, float]
    normal: tuple[float, float, float]
    forward: tuple[float, float, float]
    lateral: tuple[float, float, float]
    contact_velocity: tuple[float, float, float]
    spin_rate: float
    camber: float
    penetration: float
    body: str
    angular_velocity: tuple[float, float, float]

    def record(self) -> WheelContact:
        """The same values as a ``WheelContact`` (3-vectors as arrays)."""
        return WheelContact(
            wheel=self.wheel, point=np.array(self.point), normal=np.array(self.normal),
            forward=np.array(self.forward), lateral=np.array(self.lateral),
            contact_velocity=np.array(self.contact_velocity), spin_rate=self.spin_rate,
            camber=self.camber, penetration=self.penetration, body=self.body,
            angular_velocity=np.array(self.angular_velocity))


def cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """a x b for 3-vectors, written out (np.cross costs ~15 us a call on small arrays)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def rim_direction(axis: NDArray[np.float64], normal: NDArray[np.float64]
                  ) -> tuple[NDArray[np.float64], float]:
    """u = unit(n - (n.a) a), the direction from the contact point to the wheel centre, and
    |n - (n.a) a|."""
    w = normal - float(normal @ axis) * axis
    norm = math.sqrt(float(w @ w))
    return w / norm, norm


def contact_point(centre: NDArray[np.float64], axis: NDArray[np.float64], radius: float,
                  road: RoadSurface, iterations: int = CONTACT_ITERATIONS
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], float]:
    """Contact point p, road normal n there, rim direction u and |n - (n.a)a| (see module doc)."""
    if isinstance(road, FlatRoad):
        u, norm = rim_direction(axis, UP)
        return centre - radius * u, UP, u, norm
    normal = road_normal(road, float(centre[0]), float(centre[1]))
    for _ in range(iterations):
        u, norm = rim_direction(axis, normal)
        point = centre - radius * u
        normal = road_normal(road, float(point[0]), float(point[1]))
    u, norm = rim_direction(axis, normal)
    return centre - radius * u, normal, u, norm


def penetration_depth(point: NDArray[np.float64], normal: NDArray[np.float64],
                      road: RoadSurface) -> float:
    """Depth of ``point`` below the road along the normal: (h(x, y) - z) n_z."""
    return (road.height(float(point[0]), float(point[1])) - float(point[2])) * float(normal[2])


def wheel_frame(axis: NDArray[np.float64], normal: NDArray[np.float64]
                ) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """Forward f = unit(a x n), lateral l = n x f, and camber asin(a . n) of a wheel."""
    forward = cross(axis, normal)
    forward = forward / math.sqrt(float(forward @ forward))
    lateral = cross(normal, forward)
    camber = math.asin(max(-1.0, min(1.0, float(axis @ normal))))
    return forward, lateral, camber
