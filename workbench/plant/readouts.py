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
from .contact_readouts import PlantContacts
from .euler_kernel import euler_roll_rate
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

NAMED_DOFS = {"steer": "steer", "rear_hub": "rear_wheel", "front_hub": "front_wheel",
              "crank": "crank"}
"""Skeleton joint name -> its name among the plant state's coordinates."""


class PlantReadouts(PlantContacts):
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
    _crank_angle: float
    _wrenches: "PendingWrenches"
    chain: "ChainPoses"
    _node_index: dict[str, int]
    _wheel_rows: NDArray[np.int64]
    _wheel_radii: NDArray[np.float64]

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
                pose = self._all_poses()[self._node_index[node_name]]
            else:
                pose = self.built.nodes[node_name].node.getTransform().matrix()
            cache[node_name] = pose
        return pose

    def _reads(self) -> tuple[NDArray[np.float64], ...]:
        """What a step reads of the state, from q and q' in one compiled call
        (``chain_poses.state_reads``: every node's pose, Jacobian and twist, the mass centre,
        the wheels' contact rows on a flat road), cached until the state changes (only
        where ``chain.exact``)."""
        cache = self._step_cache()
        reads = cache.get("reads")
        if reads is None:
            road = self.road
            reads = cache["reads"] = self.chain.read(
                self.positions(), self.velocities(), self._wheel_rows, self._wheel_radii,
                road.elevation if isinstance(road, FlatRoad) else math.nan)
        return reads

    def _all_poses(self) -> NDArray[np.float64]:
        """Every body node's 4 x 4 world pose (skeleton order) from ``chain_poses``, cached
        until the state changes (only where ``chain.exact``)."""
        return self._reads()[0]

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
        the state changes: from ``chain_poses`` (DART's to rounding) where the skeleton's
        joints allow, else DART's ``getJacobian``."""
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
            if self.chain.exact:
                jacobian = np.ascontiguousarray(
                    self._all_jacobians()[self._node_index[node_name], :, :dofs.size])
            else:
                jacobian = node.getJacobian(self._world)
            entry = cache[key] = (jacobian, dofs)
        return entry

    def _all_jacobians(self) -> NDArray[np.float64]:
        """Every body node's world Jacobian (nodes x 6 x max k, ``chain.dofs`` columns) from
        ``chain_poses.chain_jacobians``, cached until the state changes (only where
        ``chain.exact``)."""
        return self._reads()[1]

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
        (``body_forces.body_twist``, or its sums in ``_reads``), cached until the state
        changes."""
        cache = self._step_cache()
        key = ("twist", node_name)
        twist = cache.get(key)
        if twist is None:
            if self.chain.exact:
                twist = cache[key] = tuple(
                    self._reads()[2][self._node_index[node_name]].tolist())
            else:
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
        """Rate of the roll angle (rad/s): roll' of E^-1 omega, by ``euler_kernel``'s
        compiled solve (numpy.linalg.solve's arithmetic on this machine), which the road
        rig's compiled step uses too."""
        yaw, roll, _ = self._rear_frame_angles()
        w0, w1, w2 = self.skeleton.getVelocities()[0:3].tolist()
        return float(euler_roll_rate(yaw, roll, w0, w1, w2))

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
            # v . h in floats, h = (f_x, f_y, 0) / |(f_x, f_y)| (``heading_vector``; numpy's
            # dot on 3-vectors costs microseconds and may fuse multiply-adds).
            pose = self._pose("rear_frame")
            fx, fy = float(pose[0, 0]), float(pose[1, 0])
            vx, vy = self.velocities()[3:5].tolist()
            norm = math.sqrt(fx * fx + fy * fy)
            speed = cache["speed"] = vx * (fx / norm) + vy * (fy / norm)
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
        return np.array(self.centre_of_mass_values())

    def centre_of_mass_values(self) -> tuple[float, float, float]:
        """``centre_of_mass`` as floats, cached for the current state: from the compiled
        poses (``chain_poses.centre_of_mass``, DART's ``getCOM`` to rounding) where they
        stand in for DART's, else DART's."""
        cache = self._step_cache()
        centre = cache.get("centre_of_mass")
        if centre is None:
            if self.chain.exact:
                x, y, z = self._reads()[3].tolist()
                centre = (x, y, z)
            else:
                x, y, z = self.skeleton.getCOM().tolist()
                centre = (x, y, z)
            cache["centre_of_mass"] = centre
        return centre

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
