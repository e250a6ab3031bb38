"""Every body node's world pose and world Jacobian, read from DART once a state, and the mass
matrix assembled from them (the jointed rider's fast step).

A plant with many bodies (the jointed rider: 16 nodes, 29 dofs) needs most nodes' poses and
Jacobians for its loop-closure rows anyway (``rider_kernel``); DART's own mass matrix then
costs as much again (its composite-inertia recursion, ~2.5 bare ``World.step`` there), where
the same matrix follows from the reads in a few microseconds: the kinetic energy
T = 1/2 q'^T M q' summed over the bodies, with v_c = J_v q' + (J_w q') x c the velocity of a
body's mass centre (c = R c_b its offset from the node origin in world axes) and
I = R I_b R^T its central inertia in world axes, gives

    M = sum over bodies of  m J_c^T J_c + J_w^T I J_w,    J_c = J_v - [c]x J_w

(e.g. Featherstone, Rigid Body Dynamics Algorithms, §6.2; equal to DART's to rounding,
~4e-16 relative, ``tests/plant/test_plant_caches.py``). Joint armatures would add to M's
diagonal: ``BodyReads.exact_mass`` (checked against DART's M when built) is False then, and
the stepper asks DART.
"""

from __future__ import annotations

from typing import Callable

import dartpy as dart
import numpy as np
from numpy.typing import NDArray

from ..core.errors import ModelError
from ..core.kernel_cache import njit

EXACT_MASS = 1e-12
"""Largest difference from DART's mass matrix, relative to its largest entry, for which the
reads' matrix counts as DART's (rounding leaves ~4e-16)."""


class BodyReads:
    """The poses (4 x 4) and 6 x k world Jacobians (rows angular then linear, over the k dofs
    each node depends on, ``dofs``/``counts``) of every body node of ``skeleton``, refreshed
    by ``fresh()`` when ``version()`` (the plant's state version) has moved."""

    def __init__(self, skeleton: dart.dynamics.Skeleton, version: Callable[[], int],
                 compiled: Callable[[], tuple[NDArray[np.float64], NDArray[np.float64]]]
                 | None = None) -> None:
        self.skeleton = skeleton
        self.version = version
        self.compiled = compiled
        """Every node's pose and Jacobian at the current state as two arrays in this
        class's layout (the plant's compiled ``chain_poses``), or None: DART's
        ``getTransform`` and ``getJacobian`` a node."""
        self.nodes = [skeleton.getBodyNode(i) for i in range(skeleton.getNumBodyNodes())]
        counts = [node.getNumDependentGenCoords() for node in self.nodes]
        self.counts = np.array(counts, dtype=np.int64)
        self.dofs = np.zeros((len(self.nodes), max(counts)), dtype=np.int64)
        for k, node in enumerate(self.nodes):
            self.dofs[k, :counts[k]] = [node.getDependentGenCoordIndex(i)
                                        for i in range(counts[k])]
        self.parents = np.full(skeleton.getNumDofs(), -1, dtype=np.int64)
        """Each dof's predecessor on its path from the root (-1 at the root), from the nodes'
        dependent dofs: the kinematic tree over which M factors without fill-in
        (``kkt.solve_tree_velocity_step``)."""
        for k in range(len(self.nodes)):
            path = self.dofs[k, :counts[k]].tolist()
            for before, dof in zip(path[:-1], path[1:]):
                if not before < dof or self.parents[dof] not in (-1, before):
                    raise ModelError(f"dof {dof} of body node {k} has two predecessors: the "
                                     "skeleton is not a tree", field="skeleton", value=dof)
                self.parents[dof] = before
        self.reads = [(k, node, counts[k]) for k, node in enumerate(self.nodes)]
        self.poses = np.zeros((len(self.nodes), 4, 4))
        self.jacobians = np.zeros((len(self.nodes), 6, max(counts)))
        self.masses = np.array([node.getMass() for node in self.nodes])
        self.centres = np.array([node.getLocalCOM() for node in self.nodes], dtype=float)
        self.inertias = np.array([node.getInertia().getMoment() for node in self.nodes],
                                 dtype=float)
        self.world = dart.dynamics.Frame.World()
        self.stamp = -1
        self.mass = np.zeros((skeleton.getNumDofs(), skeleton.getNumDofs()))
        self.work = np.zeros((3, max(counts)))
        self.read()
        dart_mass = skeleton.getMassMatrix()
        self.exact_mass = bool(np.max(np.abs(self.mass_matrix() - dart_mass))
                               <= EXACT_MASS * np.max(np.abs(dart_mass)))
        """M from the reads is DART's at the skeleton's state when built (to rounding; not
        so with joint armatures or rotor inertias, which dartpy does not expose)."""
        self.stamp = -1

    def index(self, node: dart.dynamics.BodyNode) -> int:
        """The row of ``node`` in the reads."""
        return int(node.getIndexInSkeleton())

    def fresh(self) -> None:
        """Read every node's pose and Jacobian if the state changed since the last read."""
        stamp = self.version()
        if stamp != self.stamp:
            self.read()
            self.stamp = stamp

    def read(self) -> None:
        """Read every node's pose and Jacobian at the skeleton's state (``compiled``'s
        arrays where given: ``poses`` and ``jacobians`` are then those of the state, not
        copies; read them after ``fresh()``, do not keep them)."""
        if self.compiled is not None:
            self.poses, self.jacobians = self.compiled()
            return
        poses, jacobians, world = self.poses, self.jacobians, self.world
        for k, node, count in self.reads:
            poses[k] = node.getTransform().matrix()
            jacobians[k, :, :count] = node.getJacobian(world)

    def mass_matrix(self) -> NDArray[np.float64]:
        """M from the last reads (module docstring; ``fresh()`` first for the current
        state); the array is reused."""
        assemble_mass_matrix(self.poses, self.jacobians, self.dofs, self.counts, self.masses,
                             self.centres, self.inertias, self.work, self.mass)
        return self.mass


@njit(cache=True)
def assemble_mass_matrix(poses: NDArray[np.float64], jacobians: NDArray[np.float64],
                         dofs: NDArray[np.int64], counts: NDArray[np.int64],
                         masses: NDArray[np.float64], centres: NDArray[np.float64],
                         inertias: NDArray[np.float64], work: NDArray[np.float64],
                         mass: NDArray[np.float64]) -> None:
    """``mass`` <- sum of m J_c^T J_c + J_w^T I J_w over the bodies (module docstring), body k
    with pose ``poses[k]``, Jacobian ``jacobians[k]`` over the dofs ``dofs[k, :counts[k]]``,
    mass ``masses[k]``, mass centre ``centres[k]`` and central inertia ``inertias[k]`` in the
    body's axes; ``work`` (3 x max k) holds J_c."""
    n = mass.shape[0]
    for i in range(n):
        for j in range(n):
            mass[i, j] = 0.0
    rotated = np.empty((3, 3))
    world_inertia = np.empty((3, 3))
    for k in range(poses.shape[0]):
        pose, jac, count, m = poses[k], jacobians[k], counts[k], masses[k]
        c0 = pose[0, 0] * centres[k, 0] + pose[0, 1] * centres[k, 1] + pose[0, 2] * centres[k, 2]
        c1 = pose[1, 0] * centres[k, 0] + pose[1, 1] * centres[k, 1] + pose[1, 2] * centres[k, 2]
        c2 = pose[2, 0] * centres[k, 0] + pose[2, 1] * centres[k, 1] + pose[2, 2] * centres[k, 2]
        for a in range(3):  # R I_b, then (R I_b) R^T: I = R I_b R^T in world axes
            for q in range(3):
                rotated[a, q] = (pose[a, 0] * inertias[k, 0, q] + pose[a, 1] * inertias[k, 1, q]
                                 + pose[a, 2] * inertias[k, 2, q])
        for a in range(3):
            for b in range(3):
                world_inertia[a, b] = (rotated[a, 0] * pose[b, 0] + rotated[a, 1] * pose[b, 1]
                                       + rotated[a, 2] * pose[b, 2])
        for c in range(count):
            w0, w1, w2 = jac[0, c], jac[1, c], jac[2, c]
            work[0, c] = jac[3, c] - (c1 * w2 - c2 * w1)
            work[1, c] = jac[4, c] - (c2 * w0 - c0 * w2)
            work[2, c] = jac[5, c] - (c0 * w1 - c1 * w0)
        for a in range(count):
            wa0, wa1, wa2 = jac[0, a], jac[1, a], jac[2, a]
            i0 = world_inertia[0, 0] * wa0 + world_inertia[1, 0] * wa1 + world_inertia[2, 0] * wa2
            i1 = world_inertia[0, 1] * wa0 + world_inertia[1, 1] * wa1 + world_inertia[2, 1] * wa2
            i2 = world_inertia[0, 2] * wa0 + world_inertia[1, 2] * wa1 + world_inertia[2, 2] * wa2
            row = dofs[k, a]
            for b in range(a + 1):
                value = (m * (work[0, a] * work[0, b] + work[1, a] * work[1, b]
                              + work[2, a] * work[2, b])
                         + i0 * jac[0, b] + i1 * jac[1, b] + i2 * jac[2, b])
                column = dofs[k, b]
                mass[row, column] += value
                if column != row:
                    mass[column, row] += value
