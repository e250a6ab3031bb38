"""Aerodynamic drag with wind: the force along the apparent air velocity, in 3D.

The drag on bicycle and rider is F = -1/2 rho CdA |V_a| V_a, with V_a = V_ground - V_wind the
velocity of the centre of pressure relative to the air (paper §5.3 and §5.4; Martin et al.
1998). Its magnitude is 1/2 rho CdA |V_a|^2 and its direction is exactly opposite the
apparent air velocity.

The paper writes the drag per axis as F_Ax = 1/2 rho CdA V_x^2, F_Ay = 1/2 rho CdA V_y^2
(eq. 1). A square loses the sign, so a tail wind faster than the rider would still push
backwards, and the per-axis magnitudes do not add up to 1/2 rho CdA |V_a|^2 for an oblique
wind (the paper patches the sign by monitoring the yaw angle). Here the product |V_a| V_a
keeps the sign on every axis and the magnitude of the vector is right.

Wind directions follow the meteorological convention at the edges: ``wind_from_deg`` is the
compass bearing the wind blows *from* (0 north, 90 east), in a world frame with x east and
y north (the course frame). A wind from 270 deg (west) blows towards +x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.checks import check_finite
from ..core.errors import ModelError
from ..model.bodies import model_bodies

PAPER_AIR_DENSITY = 1.22
"""Air density in kg/m^3 used by the paper (§5.3, typical sea level)."""

PAPER_CDA = 0.37
"""CdA in m^2 of a road rider on the hoods without tribars (paper §5.3; Martin 1998)."""


def wind_vector(speed: float, from_deg: float) -> NDArray[np.float64]:
    """Wind velocity (3,) in world axes (x east, y north, z up) blowing from ``from_deg``.

    A wind from bearing theta (clockwise from north) travels towards theta + 180 deg:
    V_w = -speed (sin theta, cos theta, 0). The paper's eq. 2 resolves the same vector
    with the angle from the right horizontal.
    """
    theta = math.radians(from_deg)
    return np.array([-speed * math.sin(theta), -speed * math.cos(theta), 0.0])


def drag_force(velocity: ArrayLike, wind: ArrayLike, *, rho: float, cda: float
               ) -> NDArray[np.float64]:
    """Drag force (3,) in N: F = -1/2 rho CdA |V_a| V_a with V_a = velocity - wind.

    ``velocity``: ground velocity of the centre of pressure (3,), ``wind``: wind velocity
    (3,), both in m/s in world axes (paper §5.3 eq. 1 with the sign kept, see the module
    docstring).
    """
    apparent = np.asarray(velocity, dtype=float) - np.asarray(wind, dtype=float)
    return -0.5 * rho * cda * float(np.linalg.norm(apparent)) * apparent


def drag_power(velocity: ArrayLike, wind: ArrayLike, *, rho: float, cda: float) -> float:
    """Power in W the drag takes from the rider: -F . V_ground (positive when it resists).

    With a tail wind faster than the rider the drag pushes and this is negative.
    """
    return -float(np.dot(drag_force(velocity, wind, rho=rho, cda=cda),
                         np.asarray(velocity, dtype=float)))


def power_for_speed(speed: float, *, head_wind: float = 0.0, rho: float = PAPER_AIR_DENSITY,
                    cda: float = PAPER_CDA, crr: float = 0.0, mass: float = 0.0,
                    g: float = 9.81, gradient: float = 0.0) -> float:
    """Steady power in W to ride at ``speed`` on a straight road (Martin et al. 1998, eq. 1).

    P = 1/2 rho CdA (v + w)|v + w| v + Crr m g cos(atan G) v + m g sin(atan G) v, with
    ``head_wind`` w the wind component against the direction of travel (negative for a
    tail wind), gradient G = rise / run. Martin's bearing-friction and kinetic terms and the
    drivetrain efficiency are left out: the plant models neither.
    """
    apparent = speed + head_wind
    slope = math.atan(gradient)
    return (0.5 * rho * cda * apparent * abs(apparent) * speed
            + crr * mass * g * math.cos(slope) * speed + mass * g * math.sin(slope) * speed)


@dataclass(frozen=True)
class Wind:
    """Wind speed (m/s) and direction (bearing it blows from, deg), constant or a profile.

    ``kind`` is ``"constant"``, ``"time"`` (``points`` are seconds from the start) or
    ``"distance"`` (``points`` are metres along the course); ``speeds`` and ``from_deg`` give
    the values at the points, linearly interpolated (directions along the shorter arc) and held
    beyond the ends. ``vector(time, distance)`` is the wind velocity in world axes.
    """

    kind: str = "constant"
    points: tuple[float, ...] = (0.0,)
    speeds: tuple[float, ...] = (0.0,)
    from_deg: tuple[float, ...] = (0.0,)
    _unwrapped: NDArray[np.float64] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.kind not in ("constant", "time", "distance"):
            raise ModelError("wind profile kind must be constant, time or distance",
                             field="wind.kind", value=self.kind)
        n = len(self.points)
        if n == 0 or len(self.speeds) != n or len(self.from_deg) != n:
            raise ModelError("wind profile needs equally many points, speeds and directions",
                             field="wind.points", value=(n, len(self.speeds),
                                                         len(self.from_deg)))
        for name, values in (("points", self.points), ("speeds", self.speeds),
                             ("from_deg", self.from_deg)):
            for value in values:
                check_finite(value, source=None, field=f"wind.{name}")
        if any(s < 0 for s in self.speeds):
            raise ModelError("wind speed must not be negative", field="wind.speeds",
                             value=min(self.speeds))
        if any(b <= a for a, b in zip(self.points, self.points[1:])):
            raise ModelError("wind profile points must increase", field="wind.points",
                             value=self.points)
        object.__setattr__(self, "_unwrapped",
                           np.degrees(np.unwrap(np.radians(np.asarray(self.from_deg)))))

    @classmethod
    def constant(cls, speed: float = 0.0, from_deg: float = 0.0) -> Wind:
        """A steady wind of ``speed`` m/s from bearing ``from_deg``."""
        return cls("constant", (0.0,), (float(speed),), (float(from_deg),))

    def at(self, time: float, distance: float) -> tuple[float, float]:
        """(speed in m/s, bearing it blows from in deg) at this time and course distance."""
        if self.kind == "constant" or len(self.points) == 1:
            return self.speeds[0], self.from_deg[0]
        x = time if self.kind == "time" else distance
        speed = float(np.interp(x, self.points, self.speeds))
        direction = float(np.interp(x, self.points, self._unwrapped)) % 360.0
        return speed, direction

    def vector(self, time: float, distance: float) -> NDArray[np.float64]:
        """Wind velocity (3,) in world axes (x east, y north) at this time and distance."""
        speed, direction = self.at(time, distance)
        return wind_vector(speed, direction)



class AerodynamicLoad:
    """Drag with wind as a plant load, applied at the centre of pressure (paper §5.3).

    The centre of pressure is the system's centre of mass raised by ``cop_height`` (m, along
    world z); the force acts on the rear frame (which carries the rider), with the velocity of
    that point as a material point of the rear frame. ``wind`` is a ``Wind`` (constant or a
    time or distance profile); distance is the horizontal path length of the centre of mass
    since the first step. After each ``apply``: ``force`` (N, world), ``power`` (W, the drag's
    power on the bicycle, negative when it resists) and ``apparent_speed`` (m/s).
    """

    def __init__(self, *, rho: float = PAPER_AIR_DENSITY, cda: float = PAPER_CDA,
                 wind: Wind | None = None, cop_height: float = 0.0,
                 body: str | None = None) -> None:
        for name, value in (("rho", rho), ("cda", cda)):
            if not (math.isfinite(value) and value > 0):
                raise ModelError("must be a positive number", field=name, value=value)
        self.rho = float(rho)
        self.cda = float(cda)
        self.wind = wind if wind is not None else Wind.constant()
        self.cop_height = float(cop_height)
        self.body = body
        self.distance = 0.0
        self.force = np.zeros(3)
        self.power = 0.0
        self.apparent_speed = 0.0
        self.previous_point: tuple[float, float, float] | None = None
        """The centre of pressure at the last ``apply`` (for ``distance``)."""
        self._steady: tuple[Wind, list[float]] | None = None

    def _wind_now(self, time: float) -> list[float]:
        """The wind velocity (world axes, floats) at ``time`` and the load's distance; a
        constant wind's vector is worked out once (per ``wind`` object)."""
        wind = self.wind
        steady = wind.kind == "constant" or len(wind.points) == 1
        if not steady:
            return wind.vector(time, self.distance).tolist()
        if self._steady is None or self._steady[0] is not wind:
            self._steady = (wind, wind.vector(time, self.distance).tolist())
        return self._steady[1]

    def carrier(self, plant) -> str:
        """The body the drag acts on: ``body``, by default (set at the first call) the
        model's first rear-frame body."""
        if self.body is None:
            for rigid_body in model_bodies(plant.model):
                if rigid_body.group == "rear_frame":
                    self.body = rigid_body.name
                    return self.body
            raise ModelError("the model has no rear-frame body to carry the drag",
                             field="body")
        return self.body

    def apply(self, plant) -> None:
        """Apply the drag for the coming step."""
        body = self.carrier(plant)
        x, y, z = plant.centre_of_mass_values()
        point = (x, y, z + self.cop_height)
        if self.previous_point is not None:
            self.distance += math.hypot(x - self.previous_point[0],
                                        y - self.previous_point[1])
        self.previous_point = point
        velocity = list(plant.point_velocity(body, point))
        wind = self._wind_now(plant.time)
        # drag_force and drag_power in Python floats (numpy costs microseconds a call on
        # 3-vectors): F = -1/2 rho CdA |V_a| V_a, P = F . v.
        apparent = [v - w for v, w in zip(velocity, wind)]
        apparent_speed = math.sqrt(_dot(apparent, apparent))
        scale = -0.5 * self.rho * self.cda * apparent_speed
        force = [scale * a for a in apparent]
        self.force = np.array(force)
        self.apparent_speed = apparent_speed
        self.power = _dot(force, velocity)
        plant.apply_body_force(body, force, point)


def _dot(a: list[float], b: list[float]) -> float:
    """a . b of two 3-vectors as Python floats."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]

