"""How loads push on the plant: forces and wrenches on bodies, joint torques, generalised
forces, for the coming step. A mixin of ``BicyclePlant``.

Body forces and wrenches are summed per body node about its origin and turned into
generalised forces J^T w in one compiled call when the step (or a reader of the pending
forces) needs them (``body_forces.PendingWrenches``): a step's five tyre and drag wrenches
cost one call instead of five to nine."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.errors import ModelError
from .body_forces import PendingWrenches, three_floats

if TYPE_CHECKING:
    from .skeleton import PlantSkeleton


NO_TORQUE = (0.0, 0.0, 0.0)
"""``apply_body_wrench``'s default torque (a pure force)."""


class PlantForces:
    """The force inputs of ``BicyclePlant`` (module docstring)."""

    built: PlantSkeleton
    skeleton: Any
    dof: dict[str, int]
    n: int
    gear_ratio: float
    _tau: NDArray[np.float64]
    _joint_power: float
    _wrenches: PendingWrenches

    rear_wheel_rate: float
    joints: tuple[str, ...]
    _node_of: Any
    _origin: Any
    _world_jacobian: Any
    velocities: Any
    """(``PlantReadouts``: the body-node lookups and the per-state cached reads.)"""

    def apply_body_force(self, body_name: str, force_world: ArrayLike,
                         point_world: ArrayLike) -> None:
        """Apply a force (N, world axes) at a world point of a body, for the coming step.

        Its generalised force is J^T f, with J the linear Jacobian of the body point (held
        over the step): J = J_v - [r]x J_w from the body node's world Jacobian (J_w, J_v at
        its origin o, read once a step however many forces act on the node) and r = p - o,
        so that J^T f = J_w^T (r x f) + J_v^T f."""
        self.apply_body_wrench(body_name, force_world, point_world)

    def apply_body_wrench(self, body_name: str, force_world: ArrayLike,
                          point_world: ArrayLike,
                          torque_world: ArrayLike = NO_TORQUE) -> None:
        """Apply a force (N, world axes) at a world point of a body and a torque (N m, world
        axes) on it, for the coming step: generalised force J_w^T (r x f + m) + J_v^T f
        (``apply_body_force``'s, plus J_w^T m for the torque m). A couple of forces
        +-c, a apart, is the torque a x c.

        The wrenches on a body node are summed about its origin in floats and applied in one
        compiled call for all nodes before the step (``body_forces``)."""
        fx, fy, fz = three_floats(force_world)
        px, py, pz = three_floats(point_world)
        tx, ty, tz = (0.0, 0.0, 0.0) if torque_world is NO_TORQUE else three_floats(
            torque_world)
        if not math.isfinite(fx * fx + fy * fy + fz * fz + px * px + py * py + pz * pz
                             + tx * tx + ty * ty + tz * tz):
            raise ModelError("force, point and torque must be finite", field="force",
                             value=[fx, fy, fz, tx, ty, tz])
        node_name = self.built.body_node.get(body_name)
        if node_name is None:
            self._node_of(body_name)  # ModelError naming the unknown body
        ox, oy, oz = self._origin(node_name)
        jacobian, dofs = self._world_jacobian(node_name)
        self._wrenches.add(node_name, jacobian, dofs, px - ox, py - oy, pz - oz, fx, fy, fz,
                           tx, ty, tz)

    def apply_origin_wrench(self, body_name: str, mx: float, my: float, mz: float,
                            fx: float, fy: float, fz: float) -> None:
        """Apply a wrench on a body for the coming step given about its body node's origin
        (world axes): the torque M about the origin and the force F through it, generalised
        force J_w^T M + J_v^T F (``apply_body_wrench`` with r x f + m already summed: the
        tyre load's compiled wrenches, ``loads.tyre_kernel``)."""
        if not math.isfinite(mx * mx + my * my + mz * mz + fx * fx + fy * fy + fz * fz):
            raise ModelError("force and torque must be finite", field="force",
                             value=[fx, fy, fz, mx, my, mz])
        node_name = self.built.body_node.get(body_name)
        if node_name is None:
            self._node_of(body_name)  # ModelError naming the unknown body
        jacobian, dofs = self._world_jacobian(node_name)
        self._wrenches.add_about_origin(node_name, jacobian, dofs, mx, my, mz, fx, fy, fz)

    def apply_joint_torque(self, joint: str, torque: float) -> None:
        """Apply a torque (N m) at a joint ("steer", "rear_hub", "front_hub", "crank", or a
        flex dof, see ``joints``) for the coming step, acting on the child body with the
        reaction on the parent. Without a crank body a crank torque reaches the rear hub
        through an ideal massless transmission: tau_hub = tau_crank / gear_ratio (equal power,
        tau_crank w_crank = tau_hub w_hub)."""
        if not math.isfinite(torque):
            raise ModelError("torque must be finite", field=joint, value=torque)
        if joint == "crank" and not self.built.has_crank:
            self._tau[self.dof["rear_hub"]] += torque / self.gear_ratio
            self._joint_power += torque / self.gear_ratio * self.rear_wheel_rate
            return
        if joint not in self.dof:
            raise ModelError(f"unknown joint (expected one of {', '.join(self.joints)})",
                             field="joint", value=joint)
        self._tau[self.dof[joint]] += torque
        self._joint_power += torque * float(self.velocities()[self.dof[joint]])

    def apply_generalized_force(self, dofs: int | Sequence[int], force: float | ArrayLike
                                ) -> None:
        """Add generalised forces (N m or N) at skeleton dof indices (``dof`` maps joint
        names to them; 0-2 are the free joint's world-axes torque on the rear frame, 3-5 the
        world-axes force at the rear hub) for the coming step. Not counted in
        ``joint_power``."""
        values = np.asarray(force, dtype=float)
        if not all(map(math.isfinite, values.ravel().tolist())):
            raise ModelError("generalised force must be finite", field="force",
                             value=values.tolist())
        index = np.asarray(dofs, dtype=int)
        indices = index.ravel().tolist()
        if indices and (min(indices) < 0 or max(indices) >= self.n):
            raise ModelError(f"dof index out of range 0..{self.n - 1}", field="dofs",
                             value=index.tolist())
        self._tau[index] += values

    def generalized_forces(self) -> NDArray[np.float64]:
        """A copy of the generalised forces the loads have applied so far this step."""
        self._wrenches.flush()
        return self._tau.copy()

    def clear_forces(self) -> None:
        """Drop the forces applied so far this step (as the end of a step does)."""
        self._wrenches.clear()
        self._tau[:] = 0.0
        self._joint_power = 0.0

    def joint_power(self) -> float:
        """The power (W) of the joint torques (``apply_joint_torque``: drive, brakes, steer,
        rider joints) applied so far this step, sum tau_i q'_i at the step's start."""
        return self._joint_power

    def wheel_spin_torque(self, wheel: str) -> float:
        """The generalised force (N m) the loads have put so far this step on ``wheel``'s hub
        ("rear" or "front"), positive driving it forward: the hub torque, on the rear wheel a
        torque on a crank body through the transmission (tau_crank / gear_ratio), and the
        moment about the axle of any force applied to the wheel."""
        hub = self.dof[f"{wheel}_hub"]
        crank = self.dof["crank"] if wheel == "rear" and self.built.has_crank else None
        if self._wrenches.touches(hub) or (crank is not None and self._wrenches.touches(crank)):
            self._wrenches.flush()
        torque = float(self._tau[hub])
        if crank is not None:
            torque += float(self._tau[crank]) / self.gear_ratio
        return torque
