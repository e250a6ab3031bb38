"""The plant's wheel contacts as readouts: the knife-edge contact of each wheel with the road
(``contact.py``'s equations), as floats (``wheel_contact_values``), as one array
(``wheel_contact_array``, on a flat road from one compiled call: ``contact_kernel``) and as
``WheelContact`` records, each cached per state. A mixin of ``BicyclePlant`` (through
``PlantReadouts``)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .contact import CONTACT_ITERATIONS, ContactValues, WheelContact
from .contact_kernel import WIDTH, flat_contacts
from .course_kernel import course_contact, road_array
from .road_surface import CourseRoad, FlatRoad

if TYPE_CHECKING:
    from .road_surface import RoadSurface

WHEELS = ("rear", "front")


class PlantContacts:
    """The contact readouts of ``BicyclePlant`` (module docstring)."""

    road: "RoadSurface"
    wheel_radius: dict[str, float]
    _version: int
    _contacts_cache: tuple[int, list[WheelContact]]
    _values_cache: tuple[int, list[ContactValues]]
    _step_cache: Any
    _pose: Any
    _world_jacobian: Any
    _twist: Any
    _reads: Any
    _node_index: dict[str, int]
    _road_rows: tuple[Any, Any]
    chain: Any
    velocities: Any
    """(``PlantReadouts``: the per-state cache, poses, Jacobians, twists and rates.)"""

    def ground_point(self, wheel: str = "rear") -> tuple[float, float, float]:
        """A wheel's contact point (x, y, z) in world axes (m) as floats, cached for the
        current state (``position`` is the rear one as an array)."""
        cache = self._step_cache()
        key = ("ground_point", wheel)
        point = cache.get(key)
        if point is None:
            if self._compiled_contacts():
                point = tuple(self.wheel_contact_array()[WHEELS.index(wheel), 0:3].tolist())
            else:
                point = self._rim_contact(wheel)[0]
            cache[key] = point
        return point

    def wheel_contacts(self) -> list[WheelContact]:
        """Knife-edge contact geometry and material contact velocity of each wheel (computed
        once per step; the records are shared, do not modify them)."""
        if self._contacts_cache[0] == self._version:
            return list(self._contacts_cache[1])
        contacts = [values.record() for values in self.wheel_contact_values()]
        self._contacts_cache = (self._version, contacts)
        return list(contacts)

    def wheel_contact_values(self) -> list[ContactValues]:
        """``wheel_contacts`` as Python floats (``contact.ContactValues``), computed once per
        step (the per-step readers' form; the list is shared, do not modify it)."""
        if self._values_cache[0] == self._version:
            return self._values_cache[1]
        if self._compiled_contacts():
            values = [ContactValues(wheel, tuple(row[0:3]), tuple(row[3:6]),
                                    tuple(row[6:9]), tuple(row[9:12]), tuple(row[12:15]),
                                    row[15], row[16], row[17], f"{wheel}_wheel",
                                    tuple(row[18:21]))
                      for wheel, row in zip(WHEELS, self.wheel_contact_array().tolist())]
        else:
            values = [self._wheel_contact(wheel) for wheel in WHEELS]
        self._values_cache = (self._version, values)
        return values

    def wheel_contact_array(self) -> NDArray[np.float64]:
        """The wheels' contacts as one array, a row a wheel (rear, front), its columns
        ``contact_kernel``'s (point, normal, forward, lateral, contact velocity, spin rate,
        camber, penetration, angular velocity, centre), computed once per step: on a flat
        road in one compiled call (``contact_kernel``'s, in the plant's one read of the state
        ``_reads`` where the compiled poses stand in for DART's), else from
        ``wheel_contact_values`` (the array is shared, do not modify it)."""
        cache = self._step_cache()
        rows = cache.get("contact_array")
        if rows is None:
            road = self.road
            if isinstance(road, FlatRoad) and self.chain.exact:
                rows = cache["contact_array"] = self._reads()[4]
                return rows
            rows = cache["contact_array"] = np.empty((2, WIDTH))
            if isinstance(road, CourseRoad) and self.chain.exact:
                self._course_contacts(road, rows)
                return rows
            if isinstance(road, FlatRoad):
                flat_contacts(self._pose("rear_wheel"), *self._world_jacobian("rear_wheel"),
                              self._pose("front_wheel"), *self._world_jacobian("front_wheel"),
                              self.velocities(), self.wheel_radius["rear"],
                              self.wheel_radius["front"], road.elevation, rows)
            else:
                for row, c in zip(rows, self.wheel_contact_values()):
                    row[:] = (*c.point, *c.normal, *c.forward, *c.lateral,
                              *c.contact_velocity, c.spin_rate, c.camber, c.penetration,
                              *c.angular_velocity, *self._rim_contact(c.wheel)[3])
        return rows

    def _compiled_contacts(self) -> bool:
        """Whether ``wheel_contact_array`` comes from one compiled call (a flat road, or a
        course's with the compiled poses)."""
        road = self.road
        return isinstance(road, FlatRoad) or (isinstance(road, CourseRoad)
                                              and self.chain.exact)

    def _course_contacts(self, road: CourseRoad, rows: NDArray[np.float64]) -> None:
        """``rows`` <- both wheels' contacts on a course's road from the compiled poses and
        twists (``course_kernel.course_contact``: ``_wheel_contact``'s equations, the road's
        nearest-point searches in its order, rear then front, its search start kept)."""
        if self._road_rows[0] is not road:
            self._road_rows = (road, road_array(road))
        polyline = self._road_rows[1]
        poses, _, twists, *_ = self._reads()
        state = np.array([float(road.last_segment)])
        for row, wheel in zip(rows, WHEELS):
            k = self._node_index[f"{wheel}_wheel"]
            course_contact(poses[k], twists[k], self.wheel_radius[wheel], polyline, state, row)
        road.last_segment = int(state[0])

    def _rim_contact(self, wheel: str) -> tuple[tuple[float, float, float], ...]:
        """(contact point p, road normal n, axis a, centre c) of a wheel as floats: the rim
        point lowest along the road normal (``contact.contact_point``'s equations; on a
        curved road the normal found at the point by the same fixed-point iteration), cached
        until the state changes."""
        cache = self._step_cache()
        key = ("rim", wheel)
        found = cache.get(key)
        if found is None:
            found = cache[key] = self._find_rim_contact(wheel)
        return found

    def _find_rim_contact(self, wheel: str) -> tuple[tuple[float, float, float], ...]:
        """``_rim_contact`` computed."""
        radius = self.wheel_radius[wheel]
        road = self.road
        (_, ax, _, cx), (_, ay, _, cy), (_, az, _, cz), _ = self._pose(f"{wheel}_wheel").tolist()

        def rim_point(nx: float, ny: float, nz: float) -> tuple[float, float, float]:
            dot = nx * ax + ny * ay + nz * az
            wx, wy, wz = nx - dot * ax, ny - dot * ay, nz - dot * az
            scale = radius / math.sqrt(wx * wx + wy * wy + wz * wz)
            return cx - scale * wx, cy - scale * wy, cz - scale * wz

        def normal_at(x: float, y: float) -> tuple[float, float, float]:
            sx, sy = road.slope(x, y)
            norm = math.sqrt(sx * sx + sy * sy + 1.0)
            return -sx / norm, -sy / norm, 1.0 / norm

        if isinstance(road, FlatRoad):
            nx, ny, nz = 0.0, 0.0, 1.0
        else:
            nx, ny, nz = normal_at(cx, cy)
            for _ in range(CONTACT_ITERATIONS):
                px, py, _ = rim_point(nx, ny, nz)
                nx, ny, nz = normal_at(px, py)
        return rim_point(nx, ny, nz), (nx, ny, nz), (ax, ay, az), (cx, cy, cz)

    def _wheel_contact(self, wheel: str) -> ContactValues:
        """One wheel's ``ContactValues`` (``contact.py``'s equations in Python floats: numpy
        costs more per call on 3-vectors than the arithmetic): the point of ``_rim_contact``,
        the material point's velocity v_c + w x (p - c) (w, v_c = J q' from the wheel
        node's per-state Jacobian, which its tyre wrench uses too), the wheel frame f = unit(a x n),
        l = n x f, the camber asin(a . n)."""
        road = self.road
        (px, py, pz), (nx, ny, nz), (ax, ay, az), (cx, cy, cz) = self._rim_contact(wheel)
        wx_, wy_, wz_, vx, vy, vz = self._twist(f"{wheel}_wheel")
        dx, dy, dz = px - cx, py - cy, pz - cz
        fx, fy, fz = ay * nz - az * ny, az * nx - ax * nz, ax * ny - ay * nx
        norm = math.sqrt(fx * fx + fy * fy + fz * fz)
        fx, fy, fz = fx / norm, fy / norm, fz / norm
        return ContactValues(
            wheel=wheel, point=(px, py, pz), normal=(nx, ny, nz), forward=(fx, fy, fz),
            lateral=(ny * fz - nz * fy, nz * fx - nx * fz, nx * fy - ny * fx),
            contact_velocity=(vx + wy_ * dz - wz_ * dy, vy + wz_ * dx - wx_ * dz,
                              vz + wx_ * dy - wy_ * dx),
            spin_rate=wx_ * ax + wy_ * ay + wz_ * az,
            camber=math.asin(max(-1.0, min(1.0, ax * nx + ay * ny + az * nz))),
            penetration=(road.height(px, py) - pz) * nz, body=f"{wheel}_wheel",
            angular_velocity=(wx_, wy_, wz_))
