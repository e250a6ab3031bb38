"""Body node poses and world Jacobians from the generalised positions in compiled calls
(numba), instead of a DART ``getTransform`` and ``getJacobian`` a node (each a round trip
that wraps an Isometry3 or a matrix for Python: 3-17 us on this machine).

DART places a child node at T = T_parent T_offset T_joint(q) T_child^-1 (T_offset and
T_child the joint's fixed transforms from the parent and to the child node), with
T_joint of a free joint [exp([r]x), x] for q = (r, x) (rotation vector r, Rodrigues'
formula exp([r]x) = I + sin t / t [r]x + (1 - cos t) / t^2 [r]x^2, t = |r|, as DART
evaluates it: below t = 1e-3 its series to second order), of a revolute
joint the rotation by q about its axis a, R = cos q I + sin q [a]x + (1 - cos q) a a^T, of a
universal joint the rotation about its first axis then about its second (e.g. Lynch and
Park, Modern Robotics, 2017, §3.2.3 and §4.1); the Jacobians column by column from the joint
axes and points (``chain_jacobians``, Modern Robotics §5.1). Both equal DART's to rounding
(~1e-16; ``ChainPoses`` checks them against DART's when built, at two turned
configurations, and is not used when they differ by more than ``EXACT_POSE``: another joint
type, say).
"""

from __future__ import annotations

import math

import dartpy as dart
import numpy as np
from numpy.typing import NDArray

from ..core.kernel_cache import njit
from .contact_kernel import WIDTH, flat_contact

FREE, REVOLUTE, UNIVERSAL, BALL = 0, 1, 2, 3
"""Joint kinds of ``chain_poses``."""
EXACT_POSE = 1e-12
"""Largest difference (m, or of a rotation or Jacobian entry) from DART's poses and
Jacobians for which the compiled ones stand in for them."""
SMALL_ROTATION = 1e-3
"""Angle (rad) below which DART's exp map is its second-order series (``_vector_rotation``)."""
JOINT_KINDS = {"FreeJoint": FREE, "RevoluteJoint": REVOLUTE, "UniversalJoint": UNIVERSAL,
               "BallJoint": BALL}


@njit(cache=True)
def _axis_rotation(ax: float, ay: float, az: float, angle: float,
                   out: NDArray[np.float64]) -> None:
    """``out`` (3 x 3) <- the rotation by ``angle`` about the unit axis a (module docstring;
    a rotation vector angle * a for Rodrigues' formula)."""
    c, s = math.cos(angle), math.sin(angle)
    v = 1.0 - c
    out[0, 0] = c + v * ax * ax
    out[0, 1] = v * ax * ay - s * az
    out[0, 2] = v * ax * az + s * ay
    out[1, 0] = v * ay * ax + s * az
    out[1, 1] = c + v * ay * ay
    out[1, 2] = v * ay * az - s * ax
    out[2, 0] = v * az * ax - s * ay
    out[2, 1] = v * az * ay + s * ax
    out[2, 2] = c + v * az * az


@njit(cache=True)
def _vector_rotation(x: float, y: float, z: float, out: NDArray[np.float64]) -> None:
    """``out`` (3 x 3) <- DART's exp([r]x) of the rotation vector r = (x, y, z)
    (``math::expMapRot``): I + sin t / t K + (1 - cos t) / t^2 K^2 with K = [r]x, t = |r|,
    and below t = ``SMALL_ROTATION`` its second-order series I + K + K^2 / 2 (DART's own
    choice: the pose DART's dynamics use, within t^3 / 6 of the exact rotation)."""
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < SMALL_ROTATION:
        a, b = 1.0, 0.5
    else:
        a, b = math.sin(angle) / angle, (1.0 - math.cos(angle)) / (angle * angle)
    xx, yy, zz, xy, xz, yz = x * x, y * y, z * z, x * y, x * z, y * z
    out[0, 0] = 1.0 - b * (yy + zz)
    out[0, 1] = -a * z + b * xy
    out[0, 2] = a * y + b * xz
    out[1, 0] = a * z + b * xy
    out[1, 1] = 1.0 - b * (xx + zz)
    out[1, 2] = -a * x + b * yz
    out[2, 0] = -a * y + b * xz
    out[2, 1] = a * x + b * yz
    out[2, 2] = 1.0 - b * (xx + yy)


@njit(cache=True)
def _multiply(a: NDArray[np.float64], b: NDArray[np.float64],
              out: NDArray[np.float64]) -> None:
    """``out`` <- a b for square matrices (``out`` neither of them)."""
    n = a.shape[0]
    for i in range(n):
        for j in range(n):
            total = 0.0
            for k in range(n):
                total += a[i, k] * b[k, j]
            out[i, j] = total


@njit(cache=True)
def chain_poses(q: NDArray[np.float64], parents: NDArray[np.int64],
                kinds: NDArray[np.int64], first_dofs: NDArray[np.int64],
                axes: NDArray[np.float64], offsets: NDArray[np.float64],
                child_inverses: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    """``out[k]`` (4 x 4) <- the world pose of node k, T_parent T_offset T_joint T_child^-1
    (module docstring), for nodes in tree order (``parents[k] < k``, -1 for the root; a free
    joint's parent is the world); ``axes[k]`` the joint's two axes (universal) or its axis
    (first row; revolute), its dofs from ``first_dofs[k]`` in the skeleton's order."""
    joint = np.zeros((4, 4))
    rotation = np.empty((3, 3))
    first = np.empty((3, 3))
    second = np.empty((3, 3))
    left = np.empty((4, 4))
    step = np.empty((4, 4))
    for k in range(parents.shape[0]):
        d = first_dofs[k]
        kind = kinds[k]
        joint[0, 3] = joint[1, 3] = joint[2, 3] = 0.0
        joint[3, 3] = 1.0
        if kind == FREE or kind == BALL:
            _vector_rotation(q[d], q[d + 1], q[d + 2], rotation)
            if kind == FREE:
                joint[0, 3], joint[1, 3], joint[2, 3] = q[d + 3], q[d + 4], q[d + 5]
        elif kind == REVOLUTE:
            _axis_rotation(axes[k, 0, 0], axes[k, 0, 1], axes[k, 0, 2], q[d], rotation)
        else:
            _axis_rotation(axes[k, 0, 0], axes[k, 0, 1], axes[k, 0, 2], q[d], first)
            _axis_rotation(axes[k, 1, 0], axes[k, 1, 1], axes[k, 1, 2], q[d + 1], second)
            _multiply(first, second, rotation)
        for a in range(3):
            for b in range(3):
                joint[a, b] = rotation[a, b]
        _multiply(offsets[k], joint, left)
        if parents[k] < 0:
            _multiply(left, child_inverses[k], out[k])
        else:
            _multiply(left, child_inverses[k], step)
            _multiply(out[parents[k]], step, out[k])


@njit(cache=True)
def chain_jacobians(q: NDArray[np.float64], poses: NDArray[np.float64],
                    parents: NDArray[np.int64], kinds: NDArray[np.int64],
                    first_dofs: NDArray[np.int64], axes: NDArray[np.float64],
                    offsets: NDArray[np.float64], children: NDArray[np.float64],
                    owners: NDArray[np.int64], node_dofs: NDArray[np.int64],
                    counts: NDArray[np.int64], out: NDArray[np.float64]) -> None:
    """``out[k, :, c]`` <- column c of node k's 6 x ``counts[k]`` world Jacobian at its
    origin o_k (rows angular then linear, DART's ``getJacobian(World)``), the column of dof
    ``node_dofs[k, c]``, owned by the joint of node j = ``owners[dof]``: [w; w x (o_k - p)]
    with p the joint's point (the origin of T_j T_child, ``children[j]`` = T_child) and w its
    world axis: a revolute joint's R_F a (R_F the rotation of T_parent T_offset), a universal
    joint's R_F a_1 and R_F R(a_1, q_1) a_2, a ball joint's columns of R_j R_child (its
    rates are the angular velocity in the child's axes), a free joint's world axes (its
    rates are world angular velocity, then world velocity of p: columns [0; e_i])."""
    frame = np.empty((3, 3))
    turned = np.empty((3, 3))
    for k in range(parents.shape[0]):
        ox, oy, oz = poses[k, 0, 3], poses[k, 1, 3], poses[k, 2, 3]
        for c in range(counts[k]):
            d = node_dofs[k, c]
            j = owners[d]
            local = d - first_dofs[j]
            kind = kinds[j]
            pose, child = poses[j], children[j]
            px = pose[0, 0] * child[0, 3] + pose[0, 1] * child[1, 3] + pose[0, 2] * child[2, 3] + pose[0, 3]
            py = pose[1, 0] * child[0, 3] + pose[1, 1] * child[1, 3] + pose[1, 2] * child[2, 3] + pose[1, 3]
            pz = pose[2, 0] * child[0, 3] + pose[2, 1] * child[1, 3] + pose[2, 2] * child[2, 3] + pose[2, 3]
            if kind == FREE and local >= 3:
                for r in range(6):
                    out[k, r, c] = 0.0
                out[k, local, c] = 1.0
                continue
            if kind == FREE:
                wx, wy, wz = 0.0, 0.0, 0.0
                if local == 0:
                    wx = 1.0
                elif local == 1:
                    wy = 1.0
                else:
                    wz = 1.0
            elif kind == BALL:
                wx = pose[0, 0] * child[0, local] + pose[0, 1] * child[1, local] + pose[0, 2] * child[2, local]
                wy = pose[1, 0] * child[0, local] + pose[1, 1] * child[1, local] + pose[1, 2] * child[2, local]
                wz = pose[2, 0] * child[0, local] + pose[2, 1] * child[1, local] + pose[2, 2] * child[2, local]
            else:
                if parents[j] < 0:
                    for a in range(3):
                        for b in range(3):
                            frame[a, b] = offsets[j, a, b]
                else:
                    parent = poses[parents[j]]
                    for a in range(3):
                        for b in range(3):
                            frame[a, b] = (parent[a, 0] * offsets[j, 0, b]
                                           + parent[a, 1] * offsets[j, 1, b]
                                           + parent[a, 2] * offsets[j, 2, b])
                ax, ay, az = axes[j, 0, 0], axes[j, 0, 1], axes[j, 0, 2]
                if kind == UNIVERSAL and local == 1:
                    _axis_rotation(ax, ay, az, q[d - 1], turned)
                    bx, by, bz = axes[j, 1, 0], axes[j, 1, 1], axes[j, 1, 2]
                    ax = turned[0, 0] * bx + turned[0, 1] * by + turned[0, 2] * bz
                    ay = turned[1, 0] * bx + turned[1, 1] * by + turned[1, 2] * bz
                    az = turned[2, 0] * bx + turned[2, 1] * by + turned[2, 2] * bz
                wx = frame[0, 0] * ax + frame[0, 1] * ay + frame[0, 2] * az
                wy = frame[1, 0] * ax + frame[1, 1] * ay + frame[1, 2] * az
                wz = frame[2, 0] * ax + frame[2, 1] * ay + frame[2, 2] * az
            rx, ry, rz = ox - px, oy - py, oz - pz
            out[k, 0, c], out[k, 1, c], out[k, 2, c] = wx, wy, wz
            out[k, 3, c] = wy * rz - wz * ry
            out[k, 4, c] = wz * rx - wx * rz
            out[k, 5, c] = wx * ry - wy * rx


@njit(cache=True)
def centre_of_mass(poses: NDArray[np.float64], masses: NDArray[np.float64],
                   centres: NDArray[np.float64]) -> tuple[float, float, float]:
    """The system's mass centre sum_k m_k (o_k + R_k c_k) / sum_k m_k from the nodes' poses
    (R_k, o_k), masses m_k and mass centres c_k in their own axes."""
    total = x = y = z = 0.0
    for k in range(masses.shape[0]):
        pose, c, m = poses[k], centres[k], masses[k]
        x += m * (pose[0, 3] + pose[0, 0] * c[0] + pose[0, 1] * c[1] + pose[0, 2] * c[2])
        y += m * (pose[1, 3] + pose[1, 0] * c[0] + pose[1, 1] * c[1] + pose[1, 2] * c[2])
        z += m * (pose[2, 3] + pose[2, 0] * c[0] + pose[2, 1] * c[1] + pose[2, 2] * c[2])
        total += m
    return x / total, y / total, z / total


@njit(cache=True)
def state_reads(q: NDArray[np.float64], qd: NDArray[np.float64],
                parents: NDArray[np.int64], kinds: NDArray[np.int64],
                first_dofs: NDArray[np.int64], axes: NDArray[np.float64],
                offsets: NDArray[np.float64], child_inverses: NDArray[np.float64],
                children: NDArray[np.float64], owners: NDArray[np.int64],
                node_dofs: NDArray[np.int64], counts: NDArray[np.int64],
                masses: NDArray[np.float64], centres: NDArray[np.float64],
                wheels: NDArray[np.int64], radii: NDArray[np.float64], elevation: float,
                poses: NDArray[np.float64], jacobians: NDArray[np.float64],
                twists: NDArray[np.float64], centre: NDArray[np.float64],
                contacts: NDArray[np.float64]) -> None:
    """What a step reads of the state, in one call: every node's pose (``chain_poses``),
    world Jacobian (``chain_jacobians``) and twist (w, v_o) = J q' (``body_forces.
    body_twist``'s sums, in its order), the mass centre (``centre_of_mass``) and, for the
    nodes ``wheels`` (rear, front) of ``radii`` on the plane z = ``elevation`` (NaN: not a
    flat road, no rows), the contact rows of ``contact_kernel.flat_contact``."""
    chain_poses(q, parents, kinds, first_dofs, axes, offsets, child_inverses, poses)
    chain_jacobians(q, poses, parents, kinds, first_dofs, axes, offsets, children, owners,
                    node_dofs, counts, jacobians)
    for k in range(parents.shape[0]):
        wx = wy = wz = vx = vy = vz = 0.0
        for c in range(counts[k]):
            rate = qd[node_dofs[k, c]]
            wx += jacobians[k, 0, c] * rate
            wy += jacobians[k, 1, c] * rate
            wz += jacobians[k, 2, c] * rate
            vx += jacobians[k, 3, c] * rate
            vy += jacobians[k, 4, c] * rate
            vz += jacobians[k, 5, c] * rate
        twists[k, 0], twists[k, 1], twists[k, 2] = wx, wy, wz
        twists[k, 3], twists[k, 4], twists[k, 5] = vx, vy, vz
    centre[0], centre[1], centre[2] = centre_of_mass(poses, masses, centres)
    if elevation == elevation:
        for w in range(wheels.shape[0]):
            k = wheels[w]
            flat_contact(poses[k], jacobians[k], node_dofs[k, :counts[k]], qd, radii[w],
                         elevation, contacts[w])


class ChainPoses:
    """The compiled poses and Jacobians of a skeleton's body nodes (module docstring):
    ``poses(q)`` gives a fresh (nodes x 4 x 4) array in the skeleton's node order,
    ``jacobians(q, poses)`` a (nodes x 6 x max k) one; ``exact`` says whether they matched
    DART's when built (only then should they stand in for ``getTransform`` and
    ``getJacobian``)."""

    def __init__(self, skeleton: dart.dynamics.Skeleton) -> None:
        count = skeleton.getNumBodyNodes()
        nodes = [skeleton.getBodyNode(i) for i in range(count)]
        self.parents = np.full(count, -1, dtype=np.int64)
        self.kinds = np.zeros(count, dtype=np.int64)
        self.first_dofs = np.zeros(count, dtype=np.int64)
        self.axes = np.zeros((count, 2, 3))
        self.offsets = np.zeros((count, 4, 4))
        self.child_inverses = np.zeros((count, 4, 4))
        self.children = np.zeros((count, 4, 4))
        counts = [node.getNumDependentGenCoords() for node in nodes]
        self.counts = np.array(counts, dtype=np.int64)
        self.dofs = np.zeros((count, max(counts)), dtype=np.int64)
        """Each node's dependent dofs (row k, the first ``counts[k]``), DART's order."""
        for k, node in enumerate(nodes):
            self.dofs[k, :counts[k]] = [node.getDependentGenCoordIndex(i)
                                        for i in range(counts[k])]
        self.owners = np.zeros(skeleton.getNumDofs(), dtype=np.int64)
        self.exact = True
        self.masses = np.array([node.getMass() for node in nodes])
        self.centres = np.array([node.getLocalCOM() for node in nodes], dtype=float)
        for k, node in enumerate(nodes):
            joint = node.getParentJoint()
            kind = JOINT_KINDS.get(joint.getType())
            parent = node.getParentBodyNode()
            if kind is None or (parent is None) != (kind == FREE) or joint.getNumDofs() == 0:
                self.exact = False
                return
            self.kinds[k] = kind
            self.parents[k] = -1 if parent is None else parent.getIndexInSkeleton()
            self.first_dofs[k] = joint.getIndexInSkeleton(0)
            if kind == REVOLUTE:
                self.axes[k, 0] = joint.getAxis()
            elif kind == UNIVERSAL:
                self.axes[k, 0], self.axes[k, 1] = joint.getAxis1(), joint.getAxis2()
            self.offsets[k] = joint.getTransformFromParentBodyNode().matrix()
            self.children[k] = joint.getTransformFromChildBodyNode().matrix()
            self.child_inverses[k] = np.linalg.inv(self.children[k])
            self.owners[[joint.getIndexInSkeleton(i) for i in range(joint.getNumDofs())]] = k
        if np.any(self.parents >= np.arange(count)):
            self.exact = False
            return
        saved = skeleton.getPositions()
        worst = 0.0
        for scale in (0.3, 3e-4):  # turned well past, and within, the small-angle series
            turned = scale * np.sin(1.0 + np.arange(skeleton.getNumDofs()))
            skeleton.setPositions(turned)
            dart_poses = np.array([node.getTransform().matrix() for node in nodes])
            poses = self.poses(turned)
            worst = max(worst, float(np.max(np.abs(poses - dart_poses))))
            jacobians = self.jacobians(turned, poses)
            world = dart.dynamics.Frame.World()
            for k, node in enumerate(nodes):
                worst = max(worst, float(np.max(np.abs(
                    jacobians[k, :, :counts[k]] - node.getJacobian(world)))))
        skeleton.setPositions(saved)
        self.exact = worst <= EXACT_POSE

    def centre_of_mass(self, poses: NDArray[np.float64]) -> tuple[float, float, float]:
        """The system's mass centre (world axes) from ``poses`` (``centre_of_mass``)."""
        return centre_of_mass(poses, self.masses, self.centres)

    def jacobians(self, q: NDArray[np.float64], poses: NDArray[np.float64]
                  ) -> NDArray[np.float64]:
        """Every node's 6 x ``counts[k]`` world Jacobian (``chain_jacobians``; columns
        beyond ``counts[k]`` zero) at the positions ``q`` and their ``poses`` (a new
        array)."""
        out = np.zeros((self.parents.size, 6, self.dofs.shape[1]))
        chain_jacobians(q, poses, self.parents, self.kinds, self.first_dofs, self.axes,
                        self.offsets, self.children, self.owners, self.dofs, self.counts,
                        out)
        return out

    def read(self, q: NDArray[np.float64], qd: NDArray[np.float64],
             wheels: NDArray[np.int64], radii: NDArray[np.float64], elevation: float
             ) -> tuple[NDArray[np.float64], ...]:
        """(poses, Jacobians, twists (nodes x 6), mass centre (3,), the wheels' contact rows
        (2 x ``contact_kernel.WIDTH``, unset for ``elevation`` NaN)) at (q, q') in one call
        (``state_reads``; new arrays)."""
        count = self.parents.size
        poses = np.empty((count, 4, 4))
        jacobians = np.zeros((count, 6, self.dofs.shape[1]))
        twists = np.empty((count, 6))
        centre = np.empty(3)
        contacts = np.empty((wheels.size, WIDTH))
        state_reads(q, qd, self.parents, self.kinds, self.first_dofs, self.axes, self.offsets,
                    self.child_inverses, self.children, self.owners, self.dofs, self.counts,
                    self.masses, self.centres, wheels, radii, elevation, poses, jacobians,
                    twists, centre, contacts)
        return poses, jacobians, twists, centre, contacts

    def poses(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Every node's 4 x 4 world pose at the positions ``q`` (a new array)."""
        out = np.empty((self.parents.size, 4, 4))
        chain_poses(q, self.parents, self.kinds, self.first_dofs, self.axes, self.offsets,
                    self.child_inverses, out)
        return out
