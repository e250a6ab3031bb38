"""What the plant reports: angles, rates, positions, energies, contacts and body poses, the
named state snapshot (``state()``) and the generalised accelerations by name
(``accelerations()``). A mixin of ``BicyclePlant`` (the readouts read the skeleton; poses
and contacts are cached per state version)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import dartpy as dart
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.errors import ModelError
from .body_forces import body_twist, three_floats
from .contact import CONTACT_ITERATIONS, ContactValues, WheelContact
from .contact_kernel import WIDTH, flat_contacts
from .initial_state import heading_vector
from .road_surface import FlatRoad
from .rotations import euler_rate_matrix, euler_rate_matrix_rate, yaw_roll_pitch
from .state import COORDINATES, PlantState

if TYPE_CHECKING:
    from .body_forces import PendingWrenches
    from .chain_poses import ChainPoses
    from .constraints import RollingContacts
    from .dynamics import PlantDynamics
    from .road_surface import RoadSurface
    from .skeleton import PlantSkeleton

WHEELS = ("rear", "front")
NAMED_DOFS = {"steer": "steer", "rear_hub": "rear_wheel", "front_hub": "front_wheel",
              "crank": "crank"}
"""Skeleton joint name -> its name among the plant state's coordinates."""


class PlantReadouts:
    """The readouts of ``BicyclePlant`` (module docstring)."""

    skeleton: dart.dynamics.Skeleton
    built: "PlantSkeleton"
    dof: dict[str, int]
    n: int
    time: float
    gear_ratio: float
    springs: list[tuple[int, float, float]]
    wheel_nodes: dict[str, Any]
    wheel_radius: dict[str, float]
    rear_frame_node: Any
    road: "RoadSurface"
    rolling: "RollingContacts"
    dynamics: "PlantDynamics"
    _version: int
    _pose_version: int
    _pose_cache: dict[Any, Any]
    _node_dofs: dict[str, NDArray[np.int64]]
    _world: Any
    _contacts_cache: tuple[int, list[WheelContact]]
    _values_cache: tuple[int, list[ContactValues]]
    _crank_angle: float
    _wrenches: "PendingWrenches"
    chain: "ChainPoses"
    _node_index: dict[str, int]

    def _node_of(self, body_name: str) -> dart.dynamics.BodyNode:
        node_name = self.built.body_node.get(body_name)
        if node_name is None:
            raise ModelError(f"no such body (bodies: {', '.join(sorted(self.built.body_node))})",
                             field="body", value=body_name)
        return self.built.nodes[node_name].node

    def _step_cache(self) -> dict[Any, Any]:
        """Readouts of the current state (poses, Jacobians, the contact point, the speed),
        emptied when the state changes (``_version``: ``reset``, ``set_state``,
        ``set_configuration`` and ``step`` move it)."""
        if self._pose_version != self._version:
            self._pose_cache.clear()
            self._pose_version = self._version
        return self._pose_cache

    def _pose(self, node_name: str) -> NDArray[np.float64]:
        """4 x 4 world pose of a body node at the current step, cached until the state
        changes (the state changes only through ``reset`` and ``step``): every node's from
        the positions in one compiled call (``chain_poses``, DART's to rounding) where the
        skeleton's joints allow, else DART's ``getTransform``."""
        cache = self._step_cache()
        pose = cache.get(node_name)
        if pose is None:
            chain = self.chain
            if chain.exact:
                poses = cache.get("poses")
                if poses is None:
                    poses = cache["poses"] = chain.poses(self.positions())
                pose = poses[self._node_index[node_name]]
            else:
                pose = self.built.nodes[node_name].node.getTransform().matrix()
            cache[node_name] = pose
        return pose

    def _origin(self, node_name: str) -> tuple[float, float, float]:
        """World position of a body node's origin (floats), cached until the state changes."""
        cache = self._step_cache()
        key = ("origin", node_name)
        origin = cache.get(key)
        if origin is None:
            x, y, z = self._pose(node_name)[:3, 3].tolist()
            origin = cache[key] = (x, y, z)
        return origin

    def _world_jacobian(self, node_name: str) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """DART's 6 x k world Jacobian of a body node's origin over the k dofs it depends on
        (rows: angular, then linear velocity) and those dofs' skeleton indices, cached until
        the state changes."""
        cache = self._step_cache()
        key = ("jacobian", node_name)
        entry = cache.get(key)
        if entry is None:
            node = self.built.nodes[node_name].node
            dofs = self._node_dofs.get(node_name)
            if dofs is None:
                dofs = self._node_dofs[node_name] = np.array(
                    [node.getDependentGenCoordIndex(i)
                     for i in range(node.getNumDependentGenCoords())], dtype=np.int64)
            entry = cache[key] = (node.getJacobian(self._world), dofs)
        return entry

    def velocities(self) -> NDArray[np.float64]:
        """The skeleton's generalised velocities q' (DART's order), read once a state (the
        array is shared: do not modify it)."""
        cache = self._step_cache()
        qd = cache.get("velocities")
        if qd is None:
            qd = cache["velocities"] = self.skeleton.getVelocities()
        return qd

    def positions(self) -> NDArray[np.float64]:
        """The skeleton's generalised positions q (DART's order), read once a state (the
        array is shared: do not modify it)."""
        cache = self._step_cache()
        q = cache.get("positions")
        if q is None:
            q = cache["positions"] = self.skeleton.getPositions()
        return q

    def point_velocity(self, body_name: str, point_world: ArrayLike
                       ) -> tuple[float, float, float]:
        """World velocity (m/s) of the material point of a body at ``point_world``:
        v_p = J_v q' + (J_w q') x (p - o) from its node's world Jacobian at the origin o (the
        same per-state Jacobian as ``apply_body_force``'s)."""
        node_name = self.built.body_node.get(body_name)
        if node_name is None:
            self._node_of(body_name)  # ModelError naming the unknown body
        px, py, pz = three_floats(point_world)
        ox, oy, oz = self._origin(node_name)
        rx, ry, rz = px - ox, py - oy, pz - oz
        wx, wy, wz, vx, vy, vz = self._twist(node_name)
        return vx + wy * rz - wz * ry, vy + wz * rx - wx * rz, vz + wx * ry - wy * rx

    def _twist(self, node_name: str) -> tuple[float, float, float, float, float, float]:
        """(w, v_o) of a body node in world axes from its per-state Jacobian
        (``body_forces.body_twist``), cached until the state changes."""
        cache = self._step_cache()
        key = ("twist", node_name)
        twist = cache.get(key)
        if twist is None:
            jacobian, dofs = self._world_jacobian(node_name)
            twist = cache[key] = body_twist(jacobian, dofs, self.velocities())
        return twist

    # ------------------------------------------------------------------ named state
    def state(self) -> PlantState:
        """A snapshot of the state with named generalised coordinates and rates
        (``state.PlantState``: x, y, z of the rear hub, yaw, roll, pitch, steer, rear_wheel,
        front_wheel, crank, and every other joint by name); ``set_state(snapshot)`` restores
        it exactly."""
        q = self.skeleton.getPositions()
        qd = self.skeleton.getVelocities()
        yaw, roll, pitch = self._rear_frame_angles()
        euler_rates = np.linalg.solve(euler_rate_matrix(yaw, roll), qd[0:3])
        coordinates = {"x": float(q[3]), "y": float(q[4]), "z": float(q[5]), "yaw": yaw,
                       "roll": roll, "pitch": pitch, "crank": self.crank_angle}
        rates = {"x": float(qd[3]), "y": float(qd[4]), "z": float(qd[5]),
                 "yaw": float(euler_rates[0]), "roll": float(euler_rates[1]),
                 "pitch": float(euler_rates[2]), "crank": self.crank_rate}
        for joint, index in self.dof.items():
            name = NAMED_DOFS.get(joint, joint)
            coordinates[name] = float(q[index])
            rates[name] = float(qd[index])
        ordered = list(COORDINATES) + [name for name in coordinates if name not in COORDINATES]
        return PlantState(time=self.time, coordinates={k: coordinates[k] for k in ordered},
                          rates={k: rates[k] for k in ordered}, speed=self.speed,
                          positions=tuple(float(v) for v in q),
                          velocities=tuple(float(v) for v in qd))

    def generalized_accelerations(self) -> NDArray[np.float64]:
        """q'' of the skeleton's dofs (DART's order: 0-2 the rear frame's world angular
        acceleration, 3-5 the rear hub's world acceleration, then the joints) at the present
        state with the forces applied so far this step: the constrained solve of
        ``dynamics.PlantDynamics.accelerations`` (route 1, exact)."""
        self._wrenches.flush()
        return self.dynamics.accelerations()

    def accelerations(self) -> dict[str, float]:
        """The generalised accelerations by name (the names of ``state()``: x, y, z of the
        rear hub, yaw, roll, pitch, steer, rear_wheel, front_wheel, crank, other joints) at
        the present state with the forces applied so far this step.

        The angles' second derivatives from the rear frame's angular acceleration w':
        e'' = E^-1 (w' - E' e'), w = E e (``rotations.euler_rate_matrix``); without a crank
        body crank'' = rear_wheel'' / gear ratio."""
        qdd = self.generalized_accelerations()
        qd = self.skeleton.getVelocities()
        yaw, roll, _ = self._rear_frame_angles()
        matrix = euler_rate_matrix(yaw, roll)
        rates = np.linalg.solve(matrix, qd[0:3])
        matrix_rate = euler_rate_matrix_rate(yaw, roll, float(rates[0]), float(rates[1]))
        euler = np.linalg.solve(matrix, qdd[0:3] - matrix_rate @ rates)
        out = {"x": float(qdd[3]), "y": float(qdd[4]), "z": float(qdd[5]),
               "yaw": float(euler[0]), "roll": float(euler[1]), "pitch": float(euler[2])}
        for joint, index in self.dof.items():
            out[NAMED_DOFS.get(joint, joint)] = float(qdd[index])
        if not self.built.has_crank:
            out["crank"] = out["rear_wheel"] / self.gear_ratio
        ordered = list(COORDINATES) + [name for name in out if name not in COORDINATES]
        return {name: out[name] for name in ordered}

    # ------------------------------------------------------------------ readouts
    def _rear_frame_angles(self) -> tuple[float, float, float]:
        return yaw_roll_pitch(self._pose("rear_frame"))

    @property
    def roll(self) -> float:
        """Roll of the rear frame (rad), positive leaning right."""
        return self._rear_frame_angles()[1]

    @property
    def yaw(self) -> float:
        """Yaw (heading) of the rear frame (rad from +x, positive turning left)."""
        return self._rear_frame_angles()[0]

    @property
    def pitch(self) -> float:
        """Pitch of the rear frame (rad), positive nose down."""
        return self._rear_frame_angles()[2]

    @property
    def steer(self) -> float:
        """Steer angle (rad) about the steer axis, positive turning left."""
        return float(self.positions()[self.dof["steer"]])

    def euler_rates(self) -> NDArray[np.float64]:
        """(yaw', roll', pitch') of the rear frame (rad/s): E^-1 omega."""
        yaw, roll, _ = self._rear_frame_angles()
        omega = self.skeleton.getVelocities()[0:3]
        return np.linalg.solve(euler_rate_matrix(yaw, roll), omega)

    @property
    def roll_rate(self) -> float:
        """Rate of the roll angle (rad/s)."""
        return float(self.euler_rates()[1])

    @property
    def steer_rate(self) -> float:
        """Steer rate (rad/s)."""
        return float(self.velocities()[self.dof["steer"]])

    @property
    def speed(self) -> float:
        """Forward speed (m/s): the rear hub's velocity along the horizontal heading."""
        cache = self._step_cache()
        speed = cache.get("speed")
        if speed is None:
            speed = float(self.velocities()[3:6]
                          @ heading_vector(self._pose("rear_frame")))
            cache["speed"] = speed
        return speed

    @property
    def position(self) -> NDArray[np.float64]:
        """The rear wheel's contact point (x, y, z) in world axes (m; a copy of the value
        cached for the current state)."""
        cache = self._step_cache()
        point = cache.get("position")
        if point is None:
            point = cache["position"] = np.array(self.ground_point())
        return point.copy()

    def ground_point(self, wheel: str = "rear") -> tuple[float, float, float]:
        """A wheel's contact point (x, y, z) in world axes (m) as floats, cached for the
        current state (``position`` is the rear one as an array)."""
        cache = self._step_cache()
        key = ("ground_point", wheel)
        point = cache.get(key)
        if point is None:
            if isinstance(self.road, FlatRoad):
                point = tuple(self.wheel_contact_array()[WHEELS.index(wheel), 0:3].tolist())
            else:
                point = self._rim_contact(wheel)[0]
            cache[key] = point
        return point

    @property
    def rear_wheel_rate(self) -> float:
        """Rear wheel spin rate relative to the rear frame (rad/s, positive forward)."""
        return float(self.velocities()[self.dof["rear_hub"]])

    @property
    def front_wheel_rate(self) -> float:
        """Front wheel spin rate relative to the front frame (rad/s, positive forward)."""
        return float(self.velocities()[self.dof["front_hub"]])

    @property
    def crank_rate(self) -> float:
        """Crank spindle rate relative to the frame (rad/s): the crank joint's rate, or the
        rear wheel rate over the gear ratio for a model without a crank body."""
        if self.built.has_crank:
            return float(self.velocities()[self.dof["crank"]])
        return self.rear_wheel_rate / self.gear_ratio

    @property
    def crank_angle(self) -> float:
        """Crank angle (rad) relative to the frame since the reset."""
        if self.built.has_crank:
            return float(self.positions()[self.dof["crank"]])
        return self._crank_angle

    @property
    def joints(self) -> tuple[str, ...]:
        """Names of the joints ``apply_joint_torque``, ``joint_angle`` and ``joint_rate`` take
        (the flex dofs appear as frame_flex, rear_wheel_flex, front_wheel_flex)."""
        return tuple(self.dof) + (() if self.built.has_crank else ("crank",))

    def joint_angle(self, joint: str) -> float:
        """Angle (rad) of a joint relative to its parent body."""
        if joint == "crank":
            return self.crank_angle
        if joint not in self.dof:
            raise ModelError(f"unknown joint (expected one of {', '.join(self.joints)})",
                             field="joint", value=joint)
        return float(self.positions()[self.dof[joint]])

    def joint_rate(self, joint: str) -> float:
        """Rate (rad/s) of a joint relative to its parent body."""
        if joint == "crank":
            return self.crank_rate
        if joint not in self.dof:
            raise ModelError(f"unknown joint (expected one of {', '.join(self.joints)})",
                             field="joint", value=joint)
        return float(self.velocities()[self.dof[joint]])

    def kinetic_energy(self) -> float:
        """Kinetic energy of all bodies (J), from DART."""
        return float(self.skeleton.computeKineticEnergy())

    def potential_energy(self) -> float:
        """Gravitational potential energy sum m g z (zero at z = 0) plus flex springs k q^2/2."""
        energy = float(self.skeleton.computePotentialEnergy())
        q = self.skeleton.getPositions()
        for index, stiffness, _ in self.springs:
            energy += 0.5 * stiffness * float(q[index]) ** 2
        return energy

    def centre_of_mass(self) -> NDArray[np.float64]:
        """Centre of mass of the whole system (m, world axes)."""
        return np.asarray(self.skeleton.getCOM(), dtype=float)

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
        if isinstance(self.road, FlatRoad):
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
        road in one compiled call (``contact_kernel.flat_contacts``), else from
        ``wheel_contact_values`` (the array is shared, do not modify it)."""
        cache = self._step_cache()
        rows = cache.get("contact_array")
        if rows is None:
            rows = cache["contact_array"] = np.empty((2, WIDTH))
            road = self.road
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

    def body_centre(self, body_name: str) -> NDArray[np.float64]:
        """Centre of mass (world axes) of a model body, or of a plant body node (a node's
        centre includes every body fused into it)."""
        if body_name in self.built.nodes:
            return np.asarray(self.built.nodes[body_name].node.getCOM(), dtype=float)
        self._node_of(body_name)  # ModelError naming an unknown body
        record = self.built.nodes[self.built.body_node[body_name]]
        body = next(b for b in record.bodies if b.name == body_name)
        pose = self._pose(record.name)
        return pose[:3, 3] + pose[:3, :3] @ (np.asarray(body.com) - record.origin)

    def body_poses(self) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]:
        """{body name: (centre of mass in world axes, rotation relative to the reference
        configuration)} for every model body (fused bodies move with their node)."""
        poses = {}
        for record in self.built.nodes.values():
            pose = self._pose(record.name)
            rotation = pose[:3, :3].copy()
            origin = pose[:3, 3]
            for body in record.bodies:
                poses[body.name] = (origin + rotation @ (np.asarray(body.com) - record.origin),
                                    rotation)
        return poses
