"""Constraints of the plant: the rolling wheel contacts and the transmission, behind one
interface that both steppers iterate (the jointed rider's loops, ``rider_loops.RiderLoops``,
implement it too).

A constraint contributes ``n_rows`` rows A to the plant's constraint system, at two levels:

- ``rows(qd, with_bias=...)``: acceleration level, A q'' = b at the skeleton's current
  state, b the bias (-A' q' and the Baumgarte terms -2 a g' - a^2 g, a = ``BAUMGARTE_RATE``);
  used by the accurate stepper, the contact-force solve and (without bias) by the initial
  velocities;
- ``velocity_rows(qd, rows, target)``: velocity level, A q'+ = v_target, written into the fast
  stepper's preallocated arrays; returns the largest position error (m or rad) before the
  step, the fast stepper's drift measure.

Rolling without slip (``RollingContacts``): each knife-edge wheel's material point at its
contact has zero velocity (3 rows per wheel; the normal row is the derivative of the
holonomic contact condition), with the bias

    b = -J' q' - omega x (p' - J q') - 2 a J q' - a^2 d n

(p' the velocity of the geometric contact point moving over the wheel, d the contact's height
above the road along its normal n). Transmission (``Transmission``): the crank body drives the
rear hub through the gear ratio G, q'_hub - G q'_crank = 0.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Protocol

import dartpy as dart
import numpy as np
from numpy.typing import NDArray

from .contact import contact_point, cross, penetration_depth
from .road_surface import FlatRoad, RoadSurface, road_normal
from .rolling_kernel import flat_rolling_rows

BAUMGARTE_RATE = 20.0
"""Baumgarte stabilisation rate a (1/s): constraint errors decay like exp(-a t)."""
WHEELS = ("rear", "front")
CENTRED_COM = 1e-12
"""Offset (m) of a wheel's mass centre from its centre below which it counts as centred
(the models' wheels: 0 or ~1e-16 m, rounding of their geometry)."""


class Constraint(Protocol):
    """Rows of the plant's constraint system (module docstring)."""

    n_rows: int
    velocity_last: bool
    """True: placed after the other constraints in the fast stepper's system."""

    def rows(self, qd: NDArray[np.float64], *, with_bias: bool
             ) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...

    def velocity_rows(self, qd: NDArray[np.float64], rows: NDArray[np.float64],
                      target: NDArray[np.float64]) -> float: ...


class RollingContacts:
    """The two knife-edge wheels rolling without slip on ``road`` (3 rows per wheel)."""

    n_rows = 6
    velocity_last = False

    def __init__(self, skeleton: dart.dynamics.Skeleton,
                 wheel_nodes: dict[str, dart.dynamics.BodyNode],
                 wheel_radius: dict[str, float], road: RoadSurface,
                 compiled: Callable[[], tuple[NDArray[np.float64], NDArray[np.float64]]]
                 | None = None) -> None:
        self.skeleton = skeleton
        self.compiled = compiled
        """Every body node's pose and world Jacobian at the current state (the plant's
        compiled ``chain_poses``, rows by node index), or None: ``velocity_rows`` asks DART
        (``getCOM``/``getTransform`` and ``getJacobian`` a wheel)."""
        self.wheel_nodes = wheel_nodes
        self.wheel_radius = wheel_radius
        self.road = road
        self.world = dart.dynamics.Frame.World()
        self.indices = [wheel_nodes[wheel].getIndexInSkeleton() for wheel in WHEELS]
        """The wheel nodes' rows in the compiled poses and Jacobians."""
        self.nodes = [(3 * k, wheel_nodes[wheel], wheel_radius[wheel], np.array(
            [wheel_nodes[wheel].getDependentGenCoordIndex(i)
             for i in range(wheel_nodes[wheel].getNumDependentGenCoords())], dtype=np.int64))
            for k, wheel in enumerate(WHEELS)]
        """Per wheel: first row, node, radius and the skeleton dofs the wheel depends on (the
        columns of its node Jacobian), for ``velocity_rows``."""
        self.centred = all(float(np.linalg.norm(node.getLocalCOM())) < CENTRED_COM
                           for node in wheel_nodes.values())
        """The wheels' mass centres are their centres (to rounding): ``velocity_rows`` reads
        each centre as the node's centre of mass (a cheaper DART call than its pose)."""

    def wheel_geometry(self, wheel: str, pose: NDArray[np.float64] | None = None
                       ) -> tuple[Any, ...]:
        """Wheel node, rotation, centre, axis, contact point, normal, rim direction u and
        |n - (n.a) a| (``contact.contact_point``) at the skeleton's state, or at the wheel's
        4 x 4 world ``pose`` if given."""
        node = self.wheel_nodes[wheel]
        if pose is None:
            pose = node.getTransform().matrix()
        rotation = pose[:3, :3]
        centre = pose[:3, 3]
        axis = rotation[:, 1]
        point, normal, u, norm = contact_point(centre, axis, self.wheel_radius[wheel],
                                               self.road)
        return node, rotation, centre, axis, point, normal, u, norm

    def contact_point_velocity(self, wheel: str) -> NDArray[np.float64]:
        """Velocity p' (m/s, world axes) of ``wheel``'s geometric contact point at the
        skeleton's state (``point_velocity``)."""
        node, _, _, axis, point, normal, u, norm = self.wheel_geometry(wheel)
        return self.point_velocity(wheel, axis, normal, u, norm, node.getAngularVelocity(),
                                   node.getLinearVelocity(), point)

    def point_velocity(self, wheel: str, axis: NDArray[np.float64],
                       normal: NDArray[np.float64], u: NDArray[np.float64], norm: float,
                       omega: NDArray[np.float64], centre_velocity: NDArray[np.float64],
                       point: NDArray[np.float64]) -> NDArray[np.float64]:
        """Velocity p' of the geometric contact point p = c - r u (see ``contact.py``).

        u = w / |w|, w = n - (n.a) a: w' = n' - (n'.a + n.a') a - (n.a) a', a' = omega x a,
        u' = (w' - u (u.w')) / |w|. On a curved road n' = (dn/ds) along p' is found by a
        directional finite difference of the road normal, iterated twice (p' depends on n')."""
        radius = self.wheel_radius[wheel]
        axis_rate = cross(omega, axis)
        n_dot_a = float(normal @ axis)
        normal_rate = np.zeros(3)
        flat = isinstance(self.road, FlatRoad)
        point_velocity = centre_velocity
        for _ in range(1 if flat else 3):
            w_rate = (normal_rate - (float(normal_rate @ axis) + float(normal @ axis_rate))
                      * axis - n_dot_a * axis_rate)
            u_rate = (w_rate - u * float(u @ w_rate)) / norm
            point_velocity = centre_velocity - radius * u_rate
            if flat:
                break
            planar = math.hypot(float(point_velocity[0]), float(point_velocity[1]))
            if planar < 1e-12:
                break
            step = 1e-6 / planar
            ahead = road_normal(self.road, float(point[0] + step * point_velocity[0]),
                                float(point[1] + step * point_velocity[1]))
            behind = road_normal(self.road, float(point[0] - step * point_velocity[0]),
                                 float(point[1] - step * point_velocity[1]))
            normal_rate = (ahead - behind) / (2.0 * step)
        return point_velocity

    def rows(self, qd: NDArray[np.float64], *, with_bias: bool
             ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The 6 acceleration-level rows (rear x, y, z, front x, y, z) and their biases."""
        rows = np.zeros((6, qd.shape[0]))
        bias = np.zeros(6)
        world = self.world
        for k, wheel in enumerate(WHEELS):
            node, rotation, centre, axis, point, normal, u, norm = self.wheel_geometry(wheel)
            offset = rotation.T @ (point - centre)
            jacobian = self.skeleton.getLinearJacobian(node, offset, world)
            rows[3 * k:3 * k + 3] = jacobian
            if not with_bias:
                continue
            material_velocity = jacobian @ qd
            omega = node.getAngularVelocity()
            centre_velocity = node.getLinearVelocity()
            point_velocity = self.point_velocity(wheel, axis, normal, u, norm, omega,
                                                 centre_velocity, point)
            bias_acceleration = self.skeleton.getLinearJacobianDeriv(node, offset, world) @ qd
            height = -penetration_depth(point, normal, self.road)
            bias[3 * k:3 * k + 3] = (
                -bias_acceleration - cross(omega, point_velocity - material_velocity)
                - 2.0 * BAUMGARTE_RATE * material_velocity
                - BAUMGARTE_RATE**2 * height * normal)
        return rows, bias

    def velocity_rows(self, qd: NDArray[np.float64], rows: NDArray[np.float64],
                      target: NDArray[np.float64]) -> float:
        """Fill the 3 rows per wheel of the velocity-level rolling constraint and their
        target velocities (-a d n); return the largest contact height error (m) before the
        step."""
        world = self.world
        road = self.road
        if not isinstance(road, FlatRoad):
            return self._curved_velocity_rows(rows, target)
        elevation = road.elevation
        drift = 0.0
        centred = self.centred
        compiled = self.compiled() if self.compiled is not None else None
        for (first, node, radius, dofs), index in zip(self.nodes, self.indices):
            if compiled is not None:
                poses, jacobians = compiled
                centre_height = poses[index, 2, 3]
                jacobian = np.ascontiguousarray(jacobians[index, :, :dofs.size])
            else:
                centre_height = (node.getCOM()[2] if centred
                                 else node.getTransform().translation()[2])
                jacobian = node.getJacobian(world)
            height = flat_rolling_rows(jacobian, dofs, float(centre_height),
                                       radius, elevation, BAUMGARTE_RATE, first, rows, target)
            if height > drift:
                drift = height
            elif -height > drift:
                drift = -height
        return drift

    def _curved_velocity_rows(self, rows: NDArray[np.float64], target: NDArray[np.float64]
                              ) -> float:
        """``velocity_rows`` on a curved road (the contact point from ``contact_point``)."""
        drift = 0.0
        for first, node, radius, _ in self.nodes:
            pose = node.getTransform().matrix()
            rotation, centre = pose[:3, :3], pose[:3, 3]
            point, normal, _, _ = contact_point(centre, rotation[:, 1], radius, self.road)
            offset = rotation.T @ (point - centre)
            height = -penetration_depth(point, normal, self.road)
            target[first:first + 3] = (-BAUMGARTE_RATE * height) * normal
            rows[first:first + 3] = self.skeleton.getLinearJacobian(node, offset, self.world)
            drift = max(drift, abs(height))
        return drift


class Transmission:
    """The crank body driving the rear hub: q'_hub - G q'_crank = 0 (1 row), G the gear
    ratio read from ``gear_ratio()`` each time (the plant's, changed by shifting)."""

    n_rows = 1
    velocity_last = True

    def __init__(self, n: int, hub_dof: int, crank_dof: int,
                 gear_ratio: Callable[[], float]) -> None:
        self.n = n
        self.hub_dof = hub_dof
        self.crank_dof = crank_dof
        self.gear_ratio = gear_ratio

    def rows(self, qd: NDArray[np.float64], *, with_bias: bool
             ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The row (1 at the hub, -G at the crank) and its bias -2 a (row . q')."""
        row = np.zeros((1, self.n))
        row[0, self.hub_dof] = 1.0
        row[0, self.crank_dof] = -self.gear_ratio()
        bias = np.zeros(1)
        if with_bias:
            bias[0] = -2.0 * BAUMGARTE_RATE * float(row[0] @ qd)
        return row, bias

    def velocity_rows(self, qd: NDArray[np.float64], rows: NDArray[np.float64],
                      target: NDArray[np.float64]) -> float:
        """The same row at velocity level, target zero (no position error to measure)."""
        rows[0, self.hub_dof] = 1.0
        rows[0, self.crank_dof] = -self.gear_ratio()
        target[0] = 0.0
        return 0.0
