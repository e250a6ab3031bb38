"""Forces and wrenches on bodies as generalised forces, compiled with numba
(``apply_body_force``, ``apply_body_wrench``).

A force f (world axes) at a world point p of a body node with world Jacobian J = [J_w; J_v]
at its origin o (DART's 6 x k over the k dofs the node depends on, angular rows first) does the virtual work f . v_p with
v_p = J_v q' + (J_w q') x r, r = p - o, so its generalised force is

    tau = J_p^T f = J_v^T f + J_w^T (r x f)

and a torque m (world axes) on the body adds J_w^T m (the principle of virtual work, e.g.
Featherstone, Rigid Body Dynamics Algorithms, §2.9). The wrenches on a node within a step
add up about its origin, F = sum f_i, M = sum (r_i x f_i + m_i), and one compiled call
(``add_body_wrenches``) adds tau += J_w^T M + J_v^T F for every node a step's loads pushed
on: in numpy the same is a 6-vector, a vector-matrix product and an add a force, three
calls of a few microseconds each.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.kernel_cache import njit


@njit(cache=True)
def add_body_wrenches(tau: NDArray[np.float64], jacobians: tuple[NDArray[np.float64], ...],
                      dofs: tuple[NDArray[np.int64], ...],
                      wrenches: tuple[tuple[float, ...], ...]) -> None:
    """tau += J_w,k^T M_k + J_v,k^T F_k for every node k (module docstring): ``jacobians``
    and ``dofs`` tuples of the nodes' 6 x k world Jacobians and their columns' skeleton
    dofs, ``wrenches`` a tuple of (M_x, M_y, M_z, F_x, F_y, F_z) about each node's origin
    (for one force on a node the sum of the former one-force kernel, in its order)."""
    for k in range(len(jacobians)):
        jacobian = jacobians[k]
        index = dofs[k]
        mx, my, mz, fx, fy, fz = wrenches[k]
        for c in range(index.shape[0]):
            tau[index[c]] += (mx * jacobian[0, c] + my * jacobian[1, c]
                              + mz * jacobian[2, c] + fx * jacobian[3, c]
                              + fy * jacobian[4, c] + fz * jacobian[5, c])


@njit(cache=True)
def body_twist(jacobian: NDArray[np.float64], dofs: NDArray[np.int64],
               velocities: NDArray[np.float64]) -> tuple[float, float, float, float, float,
                                                         float]:
    """(w, v_o) = J q': the node's world angular velocity and its origin's world velocity
    (the kinematics behind the module docstring's virtual work; a point r from the origin
    moves at v_o + w x r)."""
    wx = wy = wz = vx = vy = vz = 0.0
    for c in range(dofs.shape[0]):
        rate = velocities[dofs[c]]
        wx += jacobian[0, c] * rate
        wy += jacobian[1, c] * rate
        wz += jacobian[2, c] * rate
        vx += jacobian[3, c] * rate
        vy += jacobian[4, c] * rate
        vz += jacobian[5, c] * rate
    return wx, wy, wz, vx, vy, vz


class PendingWrenches:
    """The wrenches a step's loads put on body nodes, summed about each node's origin in
    Python floats (``add``) until ``flush`` adds them to ``tau`` in one compiled call. Each
    node keeps the Jacobian of the state the wrench was applied at (a wrench at a new state
    of a node first flushes the old ones)."""

    def __init__(self, tau: NDArray[np.float64]) -> None:
        self.tau = tau
        self.nodes: dict[str, tuple[NDArray[np.float64], NDArray[np.int64], list[float]]] = {}
        self._dof_sets: dict[str, frozenset[int]] = {}
        """Each node's dofs as a set, for ``touches`` (a node's dofs never change)."""

    def add(self, node_name: str, jacobian: NDArray[np.float64], dofs: NDArray[np.int64],
            rx: float, ry: float, rz: float, fx: float, fy: float, fz: float,
            tx: float = 0.0, ty: float = 0.0, tz: float = 0.0) -> None:
        """Add the force f at r from the node's origin and the torque t (world axes): M +=
        r x f + t, F += f."""
        entry = self.nodes.get(node_name)
        if entry is None or entry[0] is not jacobian:
            if entry is not None:
                self.flush()
            entry = self.nodes[node_name] = (jacobian, dofs, [0.0] * 6)
            if node_name not in self._dof_sets:
                self._dof_sets[node_name] = frozenset(dofs.tolist())
        wrench = entry[2]
        wrench[0] += ry * fz - rz * fy + tx
        wrench[1] += rz * fx - rx * fz + ty
        wrench[2] += rx * fy - ry * fx + tz
        wrench[3] += fx
        wrench[4] += fy
        wrench[5] += fz

    def add_about_origin(self, node_name: str, jacobian: NDArray[np.float64],
                         dofs: NDArray[np.int64], mx: float, my: float, mz: float,
                         fx: float, fy: float, fz: float) -> None:
        """Add the wrench (M about the node's origin, F through it; world axes): M += M,
        F += F (``add`` with the moment r x f + t already summed)."""
        entry = self.nodes.get(node_name)
        if entry is None or entry[0] is not jacobian:
            if entry is not None:
                self.flush()
            entry = self.nodes[node_name] = (jacobian, dofs, [0.0] * 6)
            if node_name not in self._dof_sets:
                self._dof_sets[node_name] = frozenset(dofs.tolist())
        wrench = entry[2]
        wrench[0] += mx
        wrench[1] += my
        wrench[2] += mz
        wrench[3] += fx
        wrench[4] += fy
        wrench[5] += fz

    def touches(self, dof: int) -> bool:
        """Whether a pending wrench acts on skeleton dof ``dof``."""
        sets = self._dof_sets
        return any(dof in sets[name] for name in self.nodes)

    def flush(self) -> None:
        """Add every pending wrench to ``tau`` (one compiled call) and forget them."""
        if not self.nodes:
            return
        entries = self.nodes.values()
        jacobians = tuple([e[0] for e in entries])
        dofs = tuple([e[1] for e in entries])
        wrenches = tuple([tuple(e[2]) for e in entries])
        self.nodes.clear()
        add_body_wrenches(self.tau, jacobians, dofs, wrenches)

    def clear(self) -> None:
        """Forget the pending wrenches (a reset, ``clear_forces``)."""
        self.nodes.clear()


def three_floats(vector: ArrayLike) -> tuple[float, float, float]:
    """A 3-vector (list, tuple or array of any shape with three entries) as floats."""
    kind = type(vector)
    if (kind is tuple or kind is list) and len(vector) == 3:
        x, y, z = vector
        if type(x) is float and type(y) is float and type(z) is float:
            return x, y, z
        if isinstance(x, (int, float)) and isinstance(y, (int, float)) and isinstance(
                z, (int, float)):
            return float(x), float(y), float(z)
    x, y, z = np.asarray(vector, dtype=float).reshape(3).tolist()
    return x, y, z
