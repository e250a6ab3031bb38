"""The tyre plant in a steady turn: the trim, and the plant linearised about it.

A bicycle on tyres turning steadily on a flat road is an equilibrium of its dynamics seen from
a frame that yaws with it: roll, pitch, hub height, steer and every velocity expressed in the
heading frame H = Rz(yaw) stay constant while the yaw grows at the rate r and the rear contact
runs round a circle of curvature kappa (Basu-Mandal, Chatterjee & Papadopoulos 2007, Proc. R.
Soc. A 463, "Hands-free circular motions of a benchmark bicycle", do the same for the rolling
bicycle). Yaw, the position on the road and the hub angles are cyclic (the road is flat, the
wheels are round), so the *reduced state*

    x = (roll, pitch, z_hub, q_joints, omega_H, v_H, q'_joints, F_slip, M_slip)

(q_joints: steer and any flex dofs; omega_H, v_H: the rear frame's angular velocity and the
rear hub's velocity in H; the tyres' relaxation lags) has a constant steady turn x*. Its rates
come from the plant's accelerations (world-frame omega' and v',
``BicyclePlant.generalized_accelerations``) turned into H: d(omega_H)/dt = omega' - r e_z x omega_H, and likewise for v_H.

Appended are the path states of a follower on a path of curvature kappa: the heading error
e_psi (rear frame yaw minus path heading), the rear contact's lateral offset e_y (left
positive) and its integral. With the contact point's velocity v_c (in H), path tangent t and
normal n: e_y' = n . v_c, s' = t . v_c / (1 - kappa e_y), e_psi' = r - kappa s'.

``TurnLinearisation.trim(speed, curvature)`` finds x*, the steer torque and the rear hub
torque of the steady turn by Newton's method (finite-difference Jacobian); ``linearise``
returns A, B of x' = A dx + B dT (T the steer torque) about it, central differences, with the
rear hub torque on a proportional speed hold (1/s) so that the forward-speed mode is damped
as the ride's ``SpeedHold`` damps it. Drag is left out (its moment about the steer axis is nil
and its lateral part small).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from ..components.tyre import TyreParameters
from ..core.errors import ModelError
from ..model.files import Model
from ..plant.plant import euler_rate_matrix, rotation_yaw_roll_pitch
from .tyre_stability import TyrePlantLinearisation

PATH_STATES = ("heading_error", "lateral_error", "lateral_integral")
SPEED_HOLD_RATE = 1.0
"""Rate (1/s) of the proportional speed hold on the rear hub torque in the linearisation."""
DIFFERENCE_STEP = 1e-6
NEWTON_TOLERANCE = 1e-9
MEMO_SIZE = 256
"""Entries a linearisation keeps of its attitude's rotation vectors and Euler rates."""


def _cross_z(rate: float, v: list[float]) -> NDArray[np.float64]:
    """(0, 0, r) x v as ``numpy.cross`` computes it (a1 b2 - a2 b1, ... with a = (0, 0, r)),
    in floats: the same operations, so the same bits."""
    return np.array([0.0 * v[2] - rate * v[1], rate * v[0] - 0.0 * v[2],
                     0.0 * v[1] - 0.0 * v[0]])


def rotation_matrix(rotation_vector: NDArray[np.float64]) -> NDArray[np.float64]:
    """R = exp([r]) by Rodrigues' formula, I + sin(t)/t [r] + (1 - cos t)/t^2 [r]^2, t = |r|
    (a tenth of the cost of scipy's Rotation for one matrix)."""
    x, y, z = (float(c) for c in rotation_vector)
    t = math.sqrt(x * x + y * y + z * z)
    skew = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    if t < 1e-9:
        return np.eye(3) + skew
    return np.eye(3) + (math.sin(t) / t) * skew + ((1.0 - math.cos(t)) / t**2) * (skew @ skew)


@dataclass(frozen=True)
class SteadyTurn:
    """A steady turn of the tyre plant: the reduced state ``state`` (see the module doc),
    ``steer_torque`` and ``hub_torque`` (N m, world sign), the yaw rate (rad/s), the path
    heading error (rad: the rear frame's yaw minus the contact's direction of travel, the
    rear sideslip with its sign flipped) at ``speed`` (m/s) and ``curvature`` (1/m, positive
    turning left)."""

    speed: float
    curvature: float
    state: NDArray[np.float64]
    steer_torque: float
    hub_torque: float
    yaw_rate: float
    heading_error: float

    @property
    def roll(self) -> float:
        """Roll of the rear frame (rad, positive leaning right)."""
        return float(self.state[0])


class TurnLinearisation:
    """The tyre plant of ``model`` (crank fused) with (rear, front) ``tyres``, in the
    reduced coordinates of the module docstring."""

    def __init__(self, model: Model, tyres: tuple[TyreParameters, TyreParameters]) -> None:
        self.lin = TyrePlantLinearisation(model, tyres)
        plant = self.lin.plant
        self.plant = plant
        self.n = plant.n
        names = sorted(plant.dof, key=plant.dof.get)
        self.position_joints = [name for name in names if not name.endswith("_hub")]
        self.rate_joints = names
        self.n_lag = 2 * len(self.lin.lagged)
        self.size = 3 + len(self.position_joints) + 6 + len(self.rate_joints) + self.n_lag
        self._steer = plant.dof["steer"]
        self._rear_hub = plant.dof["rear_hub"]
        self.mass = plant.total_mass
        self.rear_radius = plant.wheel_radius["rear"]
        self._slices = self._make_slices()
        self._rotation_vectors: dict[bytes, NDArray[np.float64]] = {}
        """(roll, pitch) -> the rear frame's rotation vector (``full_state``): a design's
        finite differences move the attitude in a few of their columns only."""
        self._euler_rates: dict[bytes, NDArray[np.float64]] = {}
        """(roll, omega) -> (yaw', roll', pitch') (``_rates``), likewise."""

    # ------------------------------------------------------------------ coordinates
    def slices(self) -> dict[str, slice]:
        """Where each group of the reduced state sits (one dict: do not modify it)."""
        return self._slices

    def _make_slices(self) -> dict[str, slice]:
        j = len(self.position_joints)
        k = len(self.rate_joints)
        return {"attitude": slice(0, 3), "joints": slice(3, 3 + j),
                "omega": slice(3 + j, 6 + j), "velocity": slice(6 + j, 9 + j),
                "rates": slice(9 + j, 9 + j + k), "lags": slice(9 + j + k, self.size)}

    def full_state(self, reduced: NDArray[np.float64]) -> NDArray[np.float64]:
        """The plant's full state (q, q', lags) at yaw 0, rear hub over the origin, hub angles
        0, for a reduced state."""
        s = self.slices()
        plant = self.plant
        q = np.zeros(self.n)
        qd = np.zeros(self.n)
        roll, pitch, height = reduced[s["attitude"]]
        key = reduced[0:2].tobytes()  # the bits: -0.0 is not 0.0 here
        vector = self._rotation_vectors.get(key)
        if vector is None:
            if len(self._rotation_vectors) > MEMO_SIZE:
                self._rotation_vectors.clear()
            vector = self._rotation_vectors[key] = Rotation.from_matrix(
                rotation_yaw_roll_pitch(0.0, roll, pitch)).as_rotvec()
        q[0:3] = vector
        q[5] = height
        for name, value in zip(self.position_joints, reduced[s["joints"]]):
            q[plant.dof[name]] = value
        qd[0:3] = reduced[s["omega"]]
        qd[3:6] = reduced[s["velocity"]]
        for name, value in zip(self.rate_joints, reduced[s["rates"]]):
            qd[plant.dof[name]] = value
        return np.concatenate([q, qd, reduced[s["lags"]]])

    def reduced_state(self, q: NDArray[np.float64], qd: NDArray[np.float64],
                      lags: NDArray[np.float64], dof: dict[str, int],
                      ground_height: float = 0.0, road_grade: float = 0.0
                      ) -> tuple[NDArray[np.float64], float]:
        """The reduced state and the yaw of a plant state (q, q' of a plant with dof indices
        ``dof``, which may hold more joints than this one's: they are left out).

        On a road of ``road_grade`` (dz/ds along the heading) the attitude and velocities are
        taken in the road's frame, the heading frame pitched down the slope by atan(grade)
        (the steady turn of the flat road is the reference on a slope too), the hub height
        along the road normal above the road at ``ground_height``."""
        # In Python floats (a tenth of the cost of 3 x 3 numpy products): R = exp([r])
        # (``rotation_matrix``), T = Ry(-slope) Rz(-yaw) (in T's frame a road rising along
        # the heading is level), roll and pitch of T R (``yaw_roll_pitch``), T w, T v.
        positions = q.tolist()
        rates = qd.tolist()
        x, y, z = positions[0:3]
        t2 = x * x + y * y + z * z
        t = math.sqrt(t2)
        if t < 1e-9:
            a, b = 1.0, 0.0
        else:
            a, b = math.sin(t) / t, (1.0 - math.cos(t)) / t2
        # R = I + a K + b K^2, K = [r]x, K^2 = r r' - t^2 I.
        r01 = -a * z + b * x * y
        r11 = 1.0 + b * (y * y - t2)
        r20, r21 = -a * y + b * x * z, a * x + b * y * z
        r00, r10 = 1.0 + b * (x * x - t2), a * z + b * x * y
        r02, r12, r22 = a * y + b * x * z, -a * x + b * y * z, 1.0 + b * (z * z - t2)
        yaw = math.atan2(-r01, r11)
        cy, sy = math.cos(yaw), math.sin(yaw)
        slope = math.atan(road_grade)
        cp, sp = math.cos(slope), math.sin(slope)
        t20, t21, t22 = -sp * cy, -sp * sy, cp
        m20 = t20 * r00 + t21 * r10 + t22 * r20
        m21 = t20 * r01 + t21 * r11 + t22 * r21
        m22 = t20 * r02 + t21 * r12 + t22 * r22
        roll = math.asin(max(-1.0, min(1.0, m21)))
        pitch = math.atan2(-m20, m22)

        def to_road(v: list[float]) -> list[float]:
            return [cp * cy * v[0] + cp * sy * v[1] + sp * v[2], -sy * v[0] + cy * v[1],
                    t20 * v[0] + t21 * v[1] + t22 * v[2]]

        reduced = ([roll, pitch, (positions[5] - ground_height) * cp]
                   + [positions[dof[name]] for name in self.position_joints]
                   + to_road(rates[0:3]) + to_road(rates[3:6])
                   + [rates[dof[name]] for name in self.rate_joints]
                   + np.asarray(lags, dtype=float).tolist())
        return np.array(reduced), yaw

    # ------------------------------------------------------------------ dynamics
    def _rates(self, reduced: NDArray[np.float64], steer_torque: float, hub_torque: float
               ) -> tuple[NDArray[np.float64], float, NDArray[np.float64]]:
        """(reduced state rate, yaw rate, rear contact point velocity in H)."""
        s = self.slices()
        lin = self.lin
        plant = self.plant
        x = self.full_state(reduced)
        torques = _Torques({self._steer: steer_torque, self._rear_hub: hub_torque})
        lin.controller = torques
        derivative = lin.derivative(x)
        n = self.n
        qdd = derivative[n:2 * n]
        roll = float(reduced[0])
        omega = reduced[s["omega"]]
        velocity = reduced[s["velocity"]]
        key = reduced[0:1].tobytes() + omega.tobytes()
        euler = self._euler_rates.get(key)
        if euler is None:
            if len(self._euler_rates) > MEMO_SIZE:
                self._euler_rates.clear()
            euler = self._euler_rates[key] = np.linalg.solve(euler_rate_matrix(0.0, roll),
                                                             omega)
        yaw_rate = float(euler[0])
        rate = np.concatenate([
            np.array([euler[1], euler[2], velocity[2]]),
            np.array([x[n + plant.dof[name]] for name in self.position_joints]),
            qdd[0:3] - _cross_z(yaw_rate, omega.tolist()),
            qdd[3:6] - _cross_z(yaw_rate, velocity.tolist()),
            np.array([qdd[plant.dof[name]] for name in self.rate_joints]),
            derivative[2 * n:]])
        contact_velocity = plant.rolling.contact_point_velocity("rear")
        return rate, yaw_rate, contact_velocity

    def rates(self, extended: NDArray[np.float64], curvature: float, steer_torque: float,
              hub_torque: float) -> NDArray[np.float64]:
        """Rate of the extended state (reduced state + path states) on a path of
        ``curvature``."""
        reduced = extended[:self.size]
        heading_error, lateral, _ = extended[self.size:]
        rate, yaw_rate, v_c = self._rates(reduced, steer_torque, hub_torque)
        tangent = np.array([math.cos(heading_error), -math.sin(heading_error)])
        normal = np.array([math.sin(heading_error), math.cos(heading_error)])
        lateral_rate = float(normal @ v_c[:2])
        path_speed = float(tangent @ v_c[:2]) / (1.0 - curvature * lateral)
        return np.concatenate([rate, [yaw_rate - curvature * path_speed, lateral_rate,
                                      lateral]])

    # ------------------------------------------------------------------ trim
    def initial_guess(self, speed: float, curvature: float) -> SteadyTurn:
        """A rolling-plant guess: lean atan(v^2 kappa / g) (world sign: leaning into a left
        turn is negative roll), kinematic steer kappa w / cos(lambda), the rolling velocities,
        the hubs lowered by the static tyre deflections."""
        b = self.lin.model.benchmark
        roll = -math.atan(speed**2 * curvature / b.g)
        steer = curvature * b.w * math.cos(roll) / math.cos(b.lam)
        plant = self.plant
        plant.reset(speed=speed, roll=roll, steer=steer)
        static = self.lin.load.static_loads(plant)
        q = plant.skeleton.getPositions()
        qd = plant.skeleton.getVelocities()
        deflection = static["rear"] / self.lin.load.parameters["rear"].vertical_stiffness \
            if static["rear"] is not None else 0.0
        q[5] -= deflection
        reduced, _ = self.reduced_state(q, qd, np.zeros(self.n_lag), plant.dof)
        return SteadyTurn(speed=speed, curvature=curvature, state=reduced, steer_torque=0.0,
                          hub_torque=0.0, yaw_rate=speed * curvature, heading_error=0.0)

    def trim(self, speed: float, curvature: float, guess: SteadyTurn | None = None
             ) -> SteadyTurn:
        """The steady turn at ``speed`` (the rear hub's speed along the heading, m/s) whose
        rear contact runs on a circle of ``curvature`` (1/m), by damped Newton iteration from
        ``guess`` (default ``initial_guess``).

        Unknowns: roll, pitch, hub height, the position joints, the hub's sideways velocity
        in H, the yaw rate, the hub spin rates, the lags, the steer and rear hub torques.
        Equations: every rate of the reduced state zero (roll, pitch, height and joint
        angles are steady by construction) and yaw rate = kappa |v_c|.
        """
        if not (math.isfinite(speed) and speed > 0.0 and math.isfinite(curvature)):
            raise ModelError("a steady turn needs a positive speed and a finite curvature",
                             field="speed/curvature", value=(speed, curvature))
        s = self.slices()
        guess = guess or self.initial_guess(speed, curvature)
        base = guess.state.copy()
        base[s["omega"]] = [0.0, 0.0, base[s["omega"]][2]]
        base[s["velocity"]] = [speed, base[s["velocity"]][1], 0.0]
        j = len(self.position_joints)
        hubs = [s["rates"].start + k for k, name in enumerate(self.rate_joints)
                if name.endswith("_hub")]
        unknown = (list(range(0, 3 + j)) + [s["velocity"].start + 1, s["omega"].start + 2]
                   + hubs + list(range(s["lags"].start, self.size)))
        steady = [k for k in range(s["omega"].start, self.size)]

        def residual(z: NDArray[np.float64]) -> NDArray[np.float64]:
            state = base.copy()
            state[unknown] = z[:-2]
            rate, yaw_rate, v_c = self._rates(state, z[-2], z[-1])
            return np.concatenate([rate[steady],
                                   [yaw_rate - curvature * math.hypot(v_c[0], v_c[1])]])

        z = np.concatenate([base[unknown], [guess.steer_torque, guess.hub_torque]])
        r = residual(z)
        for _ in range(40):
            if np.max(np.abs(r)) < NEWTON_TOLERANCE:
                break
            jac = np.empty((r.size, z.size))
            for k in range(z.size):
                h = DIFFERENCE_STEP * max(1.0, abs(z[k]))
                dz = np.zeros(z.size)
                dz[k] = h
                jac[:, k] = (residual(z + dz) - r) / h
            step = np.linalg.lstsq(jac, -r, rcond=None)[0]
            scale = 1.0
            for _ in range(8):
                trial = residual(z + scale * step)
                if np.linalg.norm(trial) < np.linalg.norm(r):
                    break
                scale *= 0.5
            z, r = z + scale * step, trial
        if np.max(np.abs(r)) > 1e-6:
            raise ModelError("no steady turn found at this speed and curvature",
                             field="speed/curvature", value=(speed, curvature))
        state = base.copy()
        state[unknown] = z[:-2]
        _, yaw_rate, v_c = self._rates(state, z[-2], z[-1])
        return SteadyTurn(speed=speed, curvature=curvature, state=state,
                          steer_torque=float(z[-2]), hub_torque=float(z[-1]),
                          yaw_rate=yaw_rate, heading_error=-math.atan2(v_c[1], v_c[0]))

    def linearise(self, turn: SteadyTurn) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """A, B of the extended state (reduced + path) about ``turn`` for the steer torque,
        by central differences, the rear hub torque on a proportional speed hold."""
        s = self.slices()
        x0 = np.concatenate([turn.state, [turn.heading_error, 0.0, 0.0]])
        hold = SPEED_HOLD_RATE * self.mass * self.rear_radius

        def f(x: NDArray[np.float64], torque: float) -> NDArray[np.float64]:
            speed_error = turn.speed - float(x[s["velocity"].start])
            return self.rates(x, turn.curvature, torque, turn.hub_torque + hold * speed_error)

        m = x0.size
        a = np.empty((m, m))
        for k in range(m):
            h = DIFFERENCE_STEP * max(1.0, abs(x0[k]))
            dx = np.zeros(m)
            dx[k] = h
            a[:, k] = (f(x0 + dx, turn.steer_torque) - f(x0 - dx, turn.steer_torque)) / (2 * h)
        h = DIFFERENCE_STEP
        b = (f(x0, turn.steer_torque + h) - f(x0, turn.steer_torque - h)) / (2 * h)
        return a, b[:, None]

    def curvature_input(self, turn: SteadyTurn) -> NDArray[np.float64]:
        """E = d(x')/d(kappa) of the extended state about ``turn``: how a change of the
        path's curvature drives the path states (the plant's own states do not see it)."""
        x0 = np.concatenate([turn.state, [turn.heading_error, 0.0, 0.0]])
        h = DIFFERENCE_STEP
        plus = self.rates(x0, turn.curvature + h, turn.steer_torque, turn.hub_torque)
        minus = self.rates(x0, turn.curvature - h, turn.steer_torque, turn.hub_torque)
        return (plus - minus) / (2 * h)


class _Torques:
    """A load applying fixed generalised forces (dof index -> N m), for the derivative."""

    def __init__(self, torques: dict[int, float]) -> None:
        self.torques = torques

    def apply(self, plant: object) -> None:
        for index, torque in self.torques.items():
            plant.apply_generalized_force(index, torque)
