"""The jointed rider's loop closures: feet on the pedals, hands on the bar, as constraint rows.

The rows (paper §4.1-4.3) that ``build_plant(model, rider_joints=True)`` adds to the plant's
constraint system (``constraints.Constraint``, through ``RiderLoops``), per leg:

- loop closure, 3 rows: the foot's pedal point equals the crank's pedal point in world
  axes, g = p_a - p_b, rows J_a - J_b (the linear Jacobians of the two material points),
  bias -(J'_a - J'_b) q' (with a ball hip the three rows are independent);
- knee in the leg's plane, 1 row: e_y . (p_knee - p_hip) = 0 in the rear frame's lateral
  axis e_y. With a spherical hip the leg could otherwise swing about its hip-pedal line (a
  zero-stiffness mode); this row *constrains* that swing (it is not damped);
- ankle profile, 1 rheonomic-in-crank-angle row: q_ankle = P(theta + phase) - P(phase), P the
  tabulated plantarflexion of ``workbench.rider.leg_linkage`` against crank angle (the right leg's
  phase 0, the left's pi). With these the leg's five joint dofs (3 + 1 + 1) are fixed by the
  crank angle: only the crank dof is left.

For a plane row g = e . (p_a - p_b), e fixed in a body F (the rear frame for the knee, the
upper body for the elbow), J_w F's angular Jacobian, d = p_a - p_b:
g' = A q', A = e^T (J_a - J_b) + (e x d)^T J_w, and the acceleration-level row A q'' = b with

    b = -[e^T (J'_a - J'_b) q' + 2 (w x e) . (v_a - v_b) + (e x d) . (J'_w q') + (w x (w x e)) . d]
        - 2 a g' - a^2 g,

a the plant's Baumgarte rate; for the ankle row g'' = q''_a - P' theta'' - P'' theta'^2. The
fast stepper uses the same A at velocity level with the target -a g. With ``hold_lean=True`` a
row q_lean = 0 holds the upper body (the rider in its reference pose, for linearisation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import dartpy as dart
import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline

from ..core.errors import ModelError
from ..rider.body import rider_pose
from ..rider.leg_linkage import ANKLE_PROFILE_CRANK_DEG, ANKLE_PROFILE_PLANTARFLEXION_DEG
from .constraints import BAUMGARTE_RATE
from .pedal_kernel import apply_pedal_table
from .rider_kernel import rider_velocity_rows

if TYPE_CHECKING:
    from .plant import BicyclePlant

SIDES = ("right", "left")
PHASE = {"right": 0.0, "left": math.pi}
"""Crank angle of each leg's pedal relative to the right crank (the left is half a turn
behind)."""
LEG_PARTS = ("thigh", "shank", "foot")
ROWS_PER_LEG = 5
ROWS_PER_ARM = 4

ANKLE_SPLINE = CubicSpline(np.radians(ANKLE_PROFILE_CRANK_DEG),
                           np.radians(ANKLE_PROFILE_PLANTARFLEXION_DEG), bc_type="periodic")
"""The ankle profile P(theta) of ``workbench.rider.leg_linkage`` (the same periodic cubic spline through
its table), with the derivatives the constraint rows need."""
ANKLE_BREAKS = np.ascontiguousarray(ANKLE_SPLINE.x)
ANKLE_COEFFICIENTS = np.ascontiguousarray(ANKLE_SPLINE.c)
"""``ANKLE_SPLINE``'s breaks and coefficients as arrays for the compiled rows (scipy's
properties convert them at every read)."""


@dataclass(frozen=True)
class RiderJointPoints:
    """Joint centres of the jointed rider in the reference configuration (world axes, m):
    per side hip, knee, ankle, pedal; and the lean axis point."""

    hip: dict[str, NDArray[np.float64]]
    knee: dict[str, NDArray[np.float64]]
    ankle: dict[str, NDArray[np.float64]]
    pedal: dict[str, NDArray[np.float64]]
    lean_axis: NDArray[np.float64]
    shoulder: dict[str, NDArray[np.float64]]
    elbow: dict[str, NDArray[np.float64]]
    hand: dict[str, NDArray[np.float64]]
    elbow_axis: dict[str, NDArray[np.float64]]
    """Unit flexion axis of each elbow, normal to the arm's plane (shoulder, elbow, wrist)."""


def rider_joint_points(model: Any) -> RiderJointPoints:
    """Joint centres of the model's rider at crank angle 0 and no lean (``rider_pose``).

    The model's rider bodies must be that pose (``load_model`` places them so)."""
    if getattr(model, "rider", None) is None or getattr(model, "fit", None) is None:
        raise ModelError("a jointed rider needs a model with a rider and a bike fit",
                         source=getattr(model, "source", None), field="rider")
    pose = rider_pose(model.rider, model.fit, 0.0)
    joints = pose.joints
    return RiderJointPoints(
        hip={s: np.asarray(joints[f"hip_{s}"], float) for s in SIDES},
        knee={s: np.asarray(joints[f"knee_{s}"], float) for s in SIDES},
        ankle={s: np.asarray(joints[f"ankle_{s}"], float) for s in SIDES},
        pedal={s: np.asarray(joints[f"pedal_{s}"], float) for s in SIDES},
        lean_axis=np.asarray(pose.lean_axis_point, float),
        shoulder={s: np.asarray(joints[f"shoulder_{s}"], float) for s in SIDES},
        elbow={s: np.asarray(joints[f"elbow_{s}"], float) for s in SIDES},
        hand={s: np.asarray(joints[f"hand_{s}"], float) for s in SIDES},
        elbow_axis={s: _unit(np.cross(joints[f"elbow_{s}"] - joints[f"shoulder_{s}"],
                                      joints[f"wrist_{s}"] - joints[f"elbow_{s}"]))
                    for s in SIDES})


def _unit(vector: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(vector, float) / float(np.linalg.norm(vector))


def arm_node_of(body_name: str) -> str | None:
    """The plant node of an arm segment body with the hands on the bar, else None."""
    for part in ("upper_arm", "forearm"):
        for side in SIDES:
            if body_name == f"rider_{part}_{side}":
                return body_name
    return None


def leg_node_of(body_name: str) -> str | None:
    """The plant node of a leg segment body (``rider_thigh_right`` -> itself), else None."""
    for part in LEG_PARTS:
        for side in SIDES:
            if body_name == f"rider_{part}_{side}":
                return body_name
    return None


def _skew(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """[v]x with [v]x u = v x u."""
    x, y, z = v.tolist()
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


class RiderConstraints:
    """The jointed rider's constraint rows (module docstring) for one plant."""

    def __init__(self, plant: "BicyclePlant", *, hold_lean: bool) -> None:
        built = plant.built
        self.plant = plant
        self.skeleton = plant.skeleton
        self.points = built.rider_points
        if self.points is None:
            raise ModelError("the plant was built without rider joints", field="rider_joints",
                             value=False)
        self.frame = built.nodes["rear_frame"]
        crank_name = "crank" if "crank" in plant.dof else "rear_frame"
        self.crank = built.nodes[crank_name]
        self.crank_dof = plant.dof.get("crank")
        self.hold_lean = hold_lean
        if hold_lean and "lean" not in plant.dof:
            raise ModelError("no lean joint to hold", field="hold_lean", value=True)
        self.lean_dof = plant.dof.get("lean")
        self.world = dart.dynamics.Frame.World()
        self.legs = []
        for side in SIDES:
            foot = built.nodes[f"rider_foot_{side}"]
            thigh = built.nodes[f"rider_thigh_{side}"]
            pedal = self.points.pedal[side]
            self.legs.append(dict(
                side=side, foot=foot.node, foot_offset=pedal - foot.origin,
                crank_offset=pedal - self.crank.origin,
                thigh=thigh.node, knee_offset=self.points.knee[side] - thigh.origin,
                hip_offset=self.points.hip[side] - self.frame.origin,
                ankle=plant.dof[f"ankle_{side}"], phase=PHASE[side],
                reference=float(ANKLE_SPLINE(PHASE[side])),
                dofs=[plant.dof[f"hip_{side}_{k}"] for k in range(3)]
                + [plant.dof[f"knee_{side}"], plant.dof[f"ankle_{side}"]]))
        self.arms = []
        if "rider_forearm_right" in built.nodes:
            upper_body = built.nodes["upper_body"]
            front = built.nodes["front_frame"]
            self.upper_body = upper_body
            for side in SIDES:
                forearm = built.nodes[f"rider_forearm_{side}"]
                upper_arm = built.nodes[f"rider_upper_arm_{side}"]
                hand = self.points.hand[side]
                self.arms.append(dict(
                    forearm=forearm.node, hand_offset=hand - forearm.origin,
                    bar_offset=hand - front.origin, front=front.node,
                    upper_arm=upper_arm.node,
                    elbow_offset=self.points.elbow[side] - upper_arm.origin,
                    shoulder_offset=self.points.shoulder[side] - upper_body.origin,
                    normal=self.points.elbow_axis[side]))
        self.arm_dofs = [plant.dof[name] for side in SIDES if self.arms
                         for name in (f"shoulder_{side}_0", f"shoulder_{side}_1",
                                      f"shoulder_{side}_2", f"elbow_{side}")]
        self.n_rows = (ROWS_PER_LEG * len(SIDES) + ROWS_PER_ARM * len(self.arms)
                       + (1 if hold_lean else 0))
        self._layout_velocity_rows(plant.n)

    def _layout_velocity_rows(self, n: int) -> None:
        """The index tables and buffers of ``velocity_rows`` (``rider_kernel``): the points as
        pairs (a, b) on the body nodes of the plant's ``body_reads``, and which rows each
        pair makes, in the order of ``rows``."""
        reads = self.plant.body_reads
        if reads is None:
            raise ModelError("the jointed rider's plant reads its bodies (BicyclePlant)",
                             field="body_reads", value=None)
        self.reads = reads
        node_index = reads.index

        point_node: list[int] = []
        point_offset: list[NDArray[np.float64]] = []

        def pair(node_a: Any, offset_a: NDArray[np.float64], node_b: Any,
                 offset_b: NDArray[np.float64]) -> int:
            point_node.extend([node_index(node_a), node_index(node_b)])
            point_offset.extend([offset_a, offset_b])
            return len(point_node) // 2 - 1

        coincident, plane, directions, ankle, phases = [], [], [], [], []
        frame = node_index(self.frame.node)
        k = 0
        for leg in self.legs:
            coincident.append((k, pair(leg["foot"], leg["foot_offset"], self.crank.node,
                                       leg["crank_offset"])))
            plane.append((k + 3, pair(leg["thigh"], leg["knee_offset"], self.frame.node,
                                      leg["hip_offset"]), frame, frame))
            directions.append((0.0, 1.0, 0.0))
            ankle.append((k + 4, leg["ankle"]))
            phases.append((leg["phase"], leg["reference"]))
            k += ROWS_PER_LEG
        for arm in self.arms:
            upper = node_index(self.upper_body.node)
            coincident.append((k, pair(arm["forearm"], arm["hand_offset"], arm["front"],
                                       arm["bar_offset"])))
            plane.append((k + 3, pair(arm["upper_arm"], arm["elbow_offset"],
                                      self.upper_body.node, arm["shoulder_offset"]),
                           upper, upper))
            directions.append(tuple(arm["normal"]))
            k += ROWS_PER_ARM
        lean = [(k, self.lean_dof)] if self.hold_lean else []
        self.row_tables = (np.array(point_node, dtype=np.int64),
                        np.array(point_offset, dtype=float).reshape(-1, 3),
                        np.array(coincident, dtype=np.int64).reshape(-1, 2),
                        np.array(plane, dtype=np.int64).reshape(-1, 4),
                        np.array(directions, dtype=float).reshape(-1, 3),
                        np.array(ankle, dtype=np.int64).reshape(-1, 2),
                        np.array(phases, dtype=float).reshape(-1, 2),
                        -1 if self.crank_dof is None else int(self.crank_dof),
                        np.array(lean, dtype=np.int64).reshape(-1, 2))
        """``rider_kernel.rider_velocity_rows``' index tables, ``point_node`` to ``lean``
        (the compiled jointed step passes them on)."""
        self._points = np.zeros((len(point_node), 3))
        self._point_jacobians = np.zeros((len(point_node), 3, n))
        columns = [list(reads.dofs[node_index(leg["foot"])]) for leg in self.legs]
        self._pedal_legs = np.array(
            [[node_index(leg["foot"])] + leg["dofs"] + [column.index(d) for d in leg["dofs"]]
             for leg, column in zip(self.legs, columns)], dtype=np.int64)
        self._pedal_offsets = np.array([leg["foot_offset"] for leg in self.legs], dtype=float)
        self._pedal_frame = frame
        self.pedal_readout = np.zeros(6)
        """The last ``apply_pedal_table``'s crank torque (N m), power (W) and the scaled
        (F_x, F_z) of the right and left pedal (N, rear frame axes)."""

    def velocity_rows(self, rows: NDArray[np.float64], target: NDArray[np.float64],
                      rate: float) -> float:
        """The rows A of ``rows`` (without bias) written into ``rows`` and the target
        velocities -rate g into ``target`` at the skeleton's state, in one compiled call
        (``rider_kernel.rider_velocity_rows``, from the plant's ``body_reads``: each body
        node's pose and world Jacobian over its dofs read once a state); returns max |g|."""
        reads = self.reads
        reads.fresh()
        return rider_velocity_rows(reads.poses, reads.jacobians, reads.dofs, reads.counts,
                                   *self.row_tables,
                                   self.skeleton.getPositions(),
                                   ANKLE_BREAKS, ANKLE_COEFFICIENTS, rate, self._points,
                                   self._point_jacobians, rows, target)

    def _crank_angle_rate(self, q: NDArray[np.float64], qd: NDArray[np.float64]
                          ) -> tuple[float, float]:
        if self.crank_dof is None:
            return 0.0, 0.0
        return float(q[self.crank_dof]), float(qd[self.crank_dof])

    def rows(self, qd: NDArray[np.float64], *, with_bias: bool, rate: float
             ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """(A, g, b): rows, position errors and acceleration-level biases (Baumgarte rate
        ``rate``; b zero without ``with_bias``) at the skeleton's current state."""
        skel, world = self.skeleton, self.world
        n = qd.shape[0]
        q = skel.getPositions()
        a_rows = np.zeros((self.n_rows, n))
        errors = np.zeros(self.n_rows)
        bias = np.zeros(self.n_rows)
        frame_pose = self.frame.node.getTransform().matrix()
        axes = frame_pose[:3, :3]

        def frame_data(node: Any) -> tuple[Any, ...]:
            """(J_w, w, J'_w q') of the body carrying the row directions."""
            jw = skel.getAngularJacobian(node, world)
            if not with_bias:
                return jw, None, None
            return jw, jw @ qd, skel.getAngularJacobianDeriv(node, world) @ qd

        rear = frame_data(self.frame.node)
        theta, theta_rate = self._crank_angle_rate(q, qd)

        def point(node: Any, offset: NDArray[np.float64]) -> NDArray[np.float64]:
            return node.getTransform().multiply(offset)

        def coincident(k: int, node_a: Any, offset_a: NDArray[np.float64], node_b: Any,
                       offset_b: NDArray[np.float64]) -> None:
            """Rows k..k+2 for p_a - p_b = 0 in world axes: J_a - J_b, b = -(J'_a - J'_b) q'
            - 2 a g' - a^2 g."""
            jac = (skel.getLinearJacobian(node_a, offset_a, world)
                   - skel.getLinearJacobian(node_b, offset_b, world))
            a_rows[k:k + 3] = jac
            errors[k:k + 3] = point(node_a, offset_a) - point(node_b, offset_b)
            if with_bias:
                jd = (skel.getLinearJacobianDeriv(node_a, offset_a, world)
                      - skel.getLinearJacobianDeriv(node_b, offset_b, world)) @ qd
                bias[k:k + 3] = -jd - 2.0 * rate * (jac @ qd) - rate * rate * errors[k:k + 3]

        def relative(k: int, directions: NDArray[np.float64], node_a: Any,
                     offset_a: NDArray[np.float64], node_b: Any,
                     offset_b: NDArray[np.float64], frame: tuple[Any, ...] = rear) -> None:
            """Rows k.. for e . (p_a - p_b) = 0, e the columns of ``directions``, fixed in
            the body whose ``frame_data`` is ``frame``."""
            frame_jw, omega, frame_jw_rate = frame
            d = point(node_a, offset_a) - point(node_b, offset_b)
            jac = (skel.getLinearJacobian(node_a, offset_a, world)
                   - skel.getLinearJacobian(node_b, offset_b, world))
            count = directions.shape[1]
            levers = directions.T @ _skew(d)                # rows e_k x d
            block = directions.T @ jac + levers @ frame_jw
            a_rows[k:k + count] = block
            errors[k:k + count] = directions.T @ d
            if with_bias:
                velocity = jac @ qd
                jd = (skel.getLinearJacobianDeriv(node_a, offset_a, world)
                      - skel.getLinearJacobianDeriv(node_b, offset_b, world)) @ qd
                spin = _skew(omega)
                e_rates = directions.T @ spin.T             # rows w x e_k
                second = (directions.T @ jd + 2.0 * e_rates @ velocity
                          + levers @ frame_jw_rate + e_rates @ spin.T @ d)
                bias[k:k + count] = (-second - 2.0 * rate * (block @ qd)
                                     - rate * rate * errors[k:k + count])

        angles = np.array([(theta + leg["phase"]) % (2 * math.pi) for leg in self.legs])
        profile = ANKLE_SPLINE(angles)
        slopes = ANKLE_SPLINE(angles, 1)
        curvatures = ANKLE_SPLINE(angles, 2) if with_bias else angles
        k = 0
        for leg, value, slope, curvature in zip(self.legs, profile, slopes, curvatures):
            coincident(k, leg["foot"], leg["foot_offset"], self.crank.node,
                       leg["crank_offset"])
            relative(k + 3, axes[:, 1:2], leg["thigh"], leg["knee_offset"], self.frame.node,
                     leg["hip_offset"])
            a_rows[k + 4, leg["ankle"]] = 1.0
            if self.crank_dof is not None:
                a_rows[k + 4, self.crank_dof] = -slope
            errors[k + 4] = float(q[leg["ankle"]]) - (float(value) - leg["reference"])
            if with_bias:
                bias[k + 4] = (float(curvature) * theta_rate ** 2
                               - 2.0 * rate * float(a_rows[k + 4] @ qd)
                               - rate * rate * errors[k + 4])
            k += ROWS_PER_LEG
        if self.arms:
            upper = frame_data(self.upper_body.node)
            upper_pose = self.upper_body.node.getTransform().matrix()
            for arm in self.arms:
                coincident(k, arm["forearm"], arm["hand_offset"], arm["front"],
                           arm["bar_offset"])
                normal = (upper_pose[:3, :3] @ arm["normal"])[:, None]
                relative(k + 3, normal, arm["upper_arm"], arm["elbow_offset"],
                         self.upper_body.node, arm["shoulder_offset"], upper)
                k += ROWS_PER_ARM
        if self.hold_lean:
            a_rows[k, self.lean_dof] = 1.0
            errors[k] = float(q[self.lean_dof])
            if with_bias:
                bias[k] = -2.0 * rate * float(qd[self.lean_dof]) - rate * rate * errors[k]
        return a_rows, errors, bias

    def close_loops(self, *, tolerance: float = 1e-12, iterations: int = 30) -> None:
        """Solve the rider's position constraints g = 0 for the leg and arm joints (the rest
        of the skeleton held; the lean kept): Newton steps dq = -A_r^-1 g over the rider's
        joint columns, applied through DART's position integration (exponential map for the
        ball joints). Needed after a reset with steer, which moves the grips on the bar.
        Raises ModelError if the rider cannot reach (the loops do not close)."""
        skel = self.skeleton
        n = skel.getNumDofs()
        columns = [dof for leg in self.legs for dof in leg["dofs"]] + self.arm_dofs
        count = ROWS_PER_LEG * len(self.legs) + ROWS_PER_ARM * len(self.arms)
        velocities = skel.getVelocities()
        for _ in range(iterations):
            a_rows, errors, _ = self.rows(np.zeros(n), with_bias=False, rate=0.0)
            if float(np.max(np.abs(errors[:count]))) < tolerance:
                break
            step = np.zeros(n)
            step[columns] = -np.linalg.solve(a_rows[:count][:, columns], errors[:count])
            skel.setVelocities(step)
            skel.integratePositions(1.0)
        else:
            skel.setVelocities(velocities)
            raise ModelError("the rider's feet and hands cannot reach the pedals and bar in "
                             "this pose", field="rider_joints", value=float(np.max(np.abs(
                                 errors[:count]))))
        skel.setVelocities(velocities)

    def loop_error(self) -> float:
        """Largest distance (m) between a foot's pedal point and its crank pedal point (or a
        hand's grip point and its point on the bar)."""
        worst = 0.0
        for arm in self.arms:
            hand = arm["forearm"].getWorldTransform().matrix()
            bar = arm["front"].getWorldTransform().matrix()
            gap = (hand[:3, :3] @ arm["hand_offset"] + hand[:3, 3]
                   - bar[:3, :3] @ arm["bar_offset"] - bar[:3, 3])
            worst = max(worst, float(np.linalg.norm(gap)))
        for leg in self.legs:
            foot = leg["foot"].getWorldTransform().matrix()
            crank = self.crank.node.getWorldTransform().matrix()
            gap = (foot[:3, :3] @ leg["foot_offset"] + foot[:3, 3]
                   - crank[:3, :3] @ leg["crank_offset"] - crank[:3, 3])
            worst = max(worst, float(np.linalg.norm(gap)))
        return worst

    def apply_pedal_force(self, side: str, force_world: NDArray[np.float64]) -> float:
        """The leg joint torques with which the leg pushes its pedal with ``force_world`` (N):
        tau = J^T F over the leg's hip, knee and ankle dofs, J the linear Jacobian of the
        foot's pedal point (virtual work: tau . q'_leg = F . v_pedal relative to the
        pelvis). The constraint passes F to the crank; the reaction acts on the pelvis.
        Returns their power at the present rates (``leg_power``'s, from the same Jacobian)."""
        leg = self.legs[SIDES.index(side)]
        jac = self.skeleton.getLinearJacobian(leg["foot"], leg["foot_offset"], self.world)
        dofs = leg["dofs"]
        torques = np.asarray(force_world, float) @ jac[:, dofs]
        self.plant.apply_generalized_force(dofs, torques)
        return float(torques @ self.plant.velocities()[dofs])

    def apply_pedal_table(self, coefficients: NDArray[np.float64], crank_angle: float,
                          scale: float, crank_length: float) -> tuple[float, float]:
        """Both pedals pushed by the pedal-force table (``PedalForces.coefficients`` at the
        tabled power, times ``scale``) at ``crank_angle`` in the rear frame's x-z plane, as
        ``apply_pedal_force`` of each side's ``PedalForces.at`` force does (the same
        equations, in one compiled call from the plant's body reads:
        ``pedal_kernel.apply_pedal_table``). Returns (crank torque N m, the leg torques'
        power W); ``pedal_readout`` holds them with the forces. Raises ModelError (and
        applies nothing) if a torque is not finite."""
        reads = self.reads
        reads.fresh()
        apply_pedal_table(coefficients, crank_angle, scale, crank_length, reads.poses,
                          reads.jacobians, reads.dofs, self._pedal_legs, self._pedal_offsets,
                          self._pedal_frame, self.plant.velocities(), self.plant.dynamics.tau,
                          self.pedal_readout)
        torque, power = self.pedal_readout[0:2].tolist()
        if not (math.isfinite(torque) and math.isfinite(power)):
            raise ModelError("the pedal forces are not finite", field="pedal_forces",
                             value=self.pedal_readout.tolist())
        return torque, power

    def leg_power(self, side: str, force_world: NDArray[np.float64]) -> float:
        """Power (W) of ``apply_pedal_force``'s torques at the present rates."""
        leg = self.legs[SIDES.index(side)]
        jac = self.skeleton.getLinearJacobian(leg["foot"], leg["foot_offset"], self.world)
        dofs = leg["dofs"]
        return float(np.asarray(force_world, float) @ jac[:, dofs]
                     @ self.skeleton.getVelocities()[dofs])



class RiderLoops:
    """``RiderConstraints`` as one of the plant's constraints (``constraints.Constraint``):
    its rows with the plant's Baumgarte rate, at acceleration and at velocity level."""

    velocity_last = False

    def __init__(self, rider: RiderConstraints) -> None:
        self.rider = rider
        self.n_rows = rider.n_rows

    def rows(self, qd: NDArray[np.float64], *, with_bias: bool
             ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Rows A and biases b (A q'' = b) at the skeleton's state."""
        rows, _, bias = self.rider.rows(qd, with_bias=with_bias, rate=BAUMGARTE_RATE)
        return rows, bias

    def velocity_rows(self, qd: NDArray[np.float64], rows: NDArray[np.float64],
                      target: NDArray[np.float64]) -> float:
        """Rows A with the target velocities -a g; returns the largest error |g|."""
        return self.rider.velocity_rows(rows, target, BAUMGARTE_RATE)
