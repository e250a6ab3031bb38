"""Controllers that ride the plant: balance, path following, upper-body lean, power input.

Every controller here is a plant *load*: an object with ``apply(plant)`` that the plant calls
before each step (``BicyclePlant.add_load``). They read the plant's world-frame readouts (roll
positive leaning right, steer positive turning left) and act through
``apply_joint_torque``. Internally the balance design uses the benchmark's axes (steer positive
to the right), converted only through ``workbench.core.frames``.

- ``BalanceController`` (paper §3.5): steer torque from roll, roll rate and the steer state,
  an LQR design on the linearised Whipple model (``workbench.reduced.whipple``) at every node of
  a speed grid, gains interpolated linearly in speed (gain scheduling). It tracks a commanded
  lean angle through the linear model's steady turn. Steering *into* the fall is what the
  gains do; turning by leaning first is what the path follower asks of it, so counter-steering
  emerges (the steer goes the "wrong" way first) without being scripted.
- ``PathFollower`` (paper §5.1): balance and path following in one gain-scheduled LQR steer
  torque from the balance state and the lateral and heading errors to a polyline (and the
  lateral error's integral), about the linear model's steady turn for the path's curvature
  just ahead.
- The upper-body lean of paper §4.3 is the rider engineer's ``workbench.loads.pedalling_rider.UpperBodyLean``
  (a load too; ``workbench.experiments.road_rides`` (``lean=True``) adds it for a model with a rider).
- ``PowerInput``: crank torque P / crank speed (paper §4.4: cadence is the result of the
  applied torque), with a floor on the speed so a standing start stays finite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import solve_continuous_are

from ..core.errors import ModelError
from ..core.frames import world_roll_steer_to_benchmark
from ..model.benchmark import BenchmarkParameters
from ..reduced.whipple import LinearMatrices, linear_matrices
from .balance_kernel import balance_arrays, balance_torque
from .track import Track, TrackPoint, wrap_angle

DESIGN_SPEEDS = tuple(float(v) for v in np.arange(1.0, 26.01, 0.5))
"""Speed nodes (m/s) of the balance gain schedule; beyond its ends the end gains hold."""

BALANCE_WEIGHTS = (0.02, 0.1, 0.2, 1.0, 2.0)
"""LQR scales (Bryson's rule): roll 0.02 rad, steer 0.1 rad, roll rate 0.2 rad/s, steer rate
1 rad/s, steer torque 2 N m. Each state costs (x / scale)^2."""


def state_space(m: LinearMatrices, speed: float
                ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A, B of x' = A x + B T for x = (roll, steer, roll rate, steer rate) in benchmark axes.

    From M q'' + v C1 q' + (g K0 + v^2 K2) q = (0, T) (Meijaard 2007, eq. 1):
    A = [[0, I], [-M^-1 K, -M^-1 v C1]], B = [0; M^-1 (0, 1)].
    """
    inverse = np.linalg.inv(m.M)
    stiffness = m.g * m.K0 + speed**2 * m.K2
    a = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-inverse @ stiffness, -inverse @ (speed * m.C1)]])
    b = np.concatenate([np.zeros(2), inverse @ np.array([0.0, 1.0])])[:, None]
    return a, b


def lqr_gains(m: LinearMatrices, speed: float, weights: tuple[float, ...] = BALANCE_WEIGHTS
              ) -> NDArray[np.float64]:
    """State-feedback gains K (4,) with T = -K x minimising the integral of x'Qx + R T^2.

    Q = diag(1/scale^2) and R = 1/torque_scale^2 from ``weights`` (Bryson's rule); K from
    the continuous algebraic Riccati equation A'P + PA - P B R^-1 B'P + Q = 0, K = R^-1 B'P.
    """
    a, b = state_space(m, speed)
    q = np.diag([1.0 / s**2 for s in weights[:4]])
    r = np.array([[1.0 / weights[4] ** 2]])
    riccati = solve_continuous_are(a, b, q, r)
    return (np.linalg.solve(r, b.T @ riccati))[0]


def steady_turn(m: LinearMatrices, speed: float, roll: float) -> tuple[float, float]:
    """Steer angle and steer torque (benchmark axes) that hold ``roll`` in a steady turn.

    The linear model at rest in q: (g K0 + v^2 K2) (roll, steer) = (0, T), so
    steer = -(g K0_11 + v^2 K2_11) roll / (g K0_12 + v^2 K2_12) and T from the second row.
    """
    stiffness = m.g * m.K0 + speed**2 * m.K2
    steer = -stiffness[0, 0] * roll / stiffness[0, 1]
    torque = stiffness[1, 0] * roll + stiffness[1, 1] * steer
    return float(steer), float(torque)


class BalanceController:
    """Gain-scheduled LQR balance: steer torque from roll, steer and their rates (paper §3.5).

    ``roll_reference`` (rad, world sign: positive leaning right) is the lean to hold; the path
    follower sets it. ``apply(plant)`` reads the plant's speed, roll, steer and rates and
    applies the steer torque (world sign) for the coming step.
    """

    def __init__(self, parameters: BenchmarkParameters, *,
                 speeds: tuple[float, ...] = DESIGN_SPEEDS,
                 weights: tuple[float, ...] = BALANCE_WEIGHTS) -> None:
        self.parameters = parameters
        self.matrices = linear_matrices(parameters)
        self.speeds = np.asarray(speeds, dtype=float)
        self.weights = weights
        self.roll_reference = 0.0
        self.last_torque = 0.0

    @cached_property
    def gain_table(self) -> NDArray[np.float64]:
        """K (4,) at each design speed (rows), designed on first use: a turn follower
        that only keeps ``roll_reference`` and ``last_torque`` here never pays for the 51
        Riccati solves (0.85 s)."""
        return np.array([lqr_gains(self.matrices, v, self.weights) for v in self.speeds])

    def gains(self, speed: float) -> NDArray[np.float64]:
        """K(v) (4,), interpolated linearly between the design speeds, held beyond them."""
        return np.array([np.interp(speed, self.speeds, self.gain_table[:, k])
                         for k in range(4)])

    def closed_loop_eigenvalues(self, speed: float) -> NDArray[np.complex128]:
        """Eigenvalues of A - B K(v) of the linear model with the scheduled gains at ``speed``."""
        a, b = state_space(self.matrices, speed)
        return np.linalg.eigvals(a - b @ self.gains(speed)[None, :])

    def benchmark_torque(self, speed: float, roll: float, steer: float, roll_rate: float,
                         steer_rate: float, roll_reference: float = 0.0) -> float:
        """Steer torque (benchmark sign) for a benchmark-axes state and a lean reference.

        T = T_ss - K(v) (x - x_ss), with x_ss = (phi_ref, delta_ss, 0, 0) and T_ss the steady
        turn of ``steady_turn`` (zero for an upright reference).
        """
        speed_for_gains = max(speed, float(self.speeds[0]))
        steer_ss, torque_ss = steady_turn(self.matrices, speed_for_gains, roll_reference)
        error = np.array([roll - roll_reference, steer - steer_ss, roll_rate, steer_rate])
        return torque_ss - float(self.gains(speed_for_gains) @ error)

    @cached_property
    def kernel_arrays(self) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                     NDArray[np.float64]]:
        """The design speeds, gains (4, speeds) and constants ``balance_kernel`` takes."""
        return balance_arrays(self)

    def world_torque(self, speed: float, roll: float, steer: float, roll_rate: float,
                     steer_rate: float) -> float:
        """Steer torque (world sign, positive turning left) from world-frame readouts:
        ``benchmark_torque`` with roll and steer mapped to the benchmark's axes and the
        torque back (a torque about an axis maps like the angle about it: steer flips sign),
        computed by ``balance_kernel.balance_torque``, the compiled form the road rig's
        one-call step uses, so that the two agree on any machine."""
        speeds, gains, constants = self.kernel_arrays
        return float(balance_torque(speed, roll, steer, roll_rate, steer_rate,
                                    self.roll_reference, speeds, gains, constants))

    def apply(self, plant: Any) -> None:
        """Apply the balance steer torque for the coming step."""
        self.last_torque = self.world_torque(plant.speed, plant.roll, plant.steer,
                                             plant.roll_rate, plant.steer_rate)
        plant.apply_joint_torque("steer", self.last_torque)


PATH_WEIGHTS = (0.05, 0.1, 0.3, 0.2, 0.1, 0.2, 0.5, 2.0)
"""LQR scales of the path follower (Bryson's rule): roll 0.05 rad, steer 0.1 rad, roll rate
0.3 rad/s, steer rate 0.2 rad/s, heading error 0.1 rad, lateral error 0.2 m, integral of the
lateral error 0.5 m s, steer torque 2 N m. Checked on the tyre plant linearised in closed loop
(``workbench.linearisation.tyre_stability``): tighter heading and lateral weights, or less steer-rate
weight, drive the tyres' 11 Hz steer (wobble-like) mode unstable at 3 m/s on light road
front ends (road59) and at 16 m/s on the benchmark."""


def path_state_space(parameters: BenchmarkParameters, m: LinearMatrices, speed: float
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A, B for x = (roll, steer, roll rate, steer rate, heading error, lateral error,
    integral of lateral error) in benchmark axes (right positive) about a straight path.

    The Whipple model of ``state_space`` plus the rear frame's yaw kinematics
    psi' = (v delta + c delta') cos(lam) / w (Meijaard 2007, eq. 7 of §4) and the rear
    contact's lateral motion y' = v psi, with the integral state z' = y.
    """
    a4, b4 = state_space(m, speed)
    a = np.zeros((7, 7))
    b = np.zeros((7, 1))
    a[:4, :4], b[:4] = a4, b4
    a[4, 1] = speed * math.cos(parameters.lam) / parameters.w
    a[4, 3] = parameters.c * math.cos(parameters.lam) / parameters.w
    a[5, 4] = speed
    a[6, 5] = 1.0
    return a, b


def steady_turn_for_curvature(parameters: BenchmarkParameters, m: LinearMatrices,
                              speed: float, curvature: float) -> tuple[float, float, float]:
    """(roll, steer, steer torque) of a steady turn of path ``curvature`` (1/m, world sign:
    positive turning left), in benchmark axes.

    The rear frame turns at v kappa_b with kappa_b = -kappa (benchmark yaw is to the right), so
    the kinematic steer is delta = kappa_b w / cos(lam); the lean balances gravity and the
    centripetal acceleration, tan(roll) = v^2 kappa_b / g (exact for a point mass, and the
    linear model's own value for small angles up to the geometric terms); the torque comes from
    the linear model's steer equation at that roll and steer. (At large lean the tyre plant's
    own steady turn, ``workbench.linearisation.steady_turn``, is the one to use.)
    """
    steer = -curvature * parameters.w / math.cos(parameters.lam)
    roll = math.atan(-speed**2 * curvature / m.g)
    stiffness = m.g * m.K0 + speed**2 * m.K2
    torque = stiffness[1, 0] * roll + stiffness[1, 1] * steer
    return float(roll), float(steer), float(torque)


class PathFollower:
    """Balance and follow a path with one gain-scheduled LQR steer torque (paper §3.5, §5.1).

    The state is the balance state (roll, steer and their rates) plus the heading error, the
    lateral error of the rear contact from the path (``Track``) and its integral; the LQR
    gains come from ``path_state_space`` at each design speed and are interpolated in speed.
    About the path's curvature ``preview_time`` ahead the state is measured from the linear
    model's steady turn (``steady_turn_for_curvature``), whose torque is fed forward. Nothing
    scripts the steering: the first steer of every turn goes the other way (counter-steering)
    because that is how the optimal controller of this plant leans into a turn.
    ``balance.roll_reference`` and ``balance.last_torque`` are kept up to date for the
    recordings and the lean controller. Designed about upright running, it holds a line and
    rides bends at moderate lean; ``workbench.control.turn_follower.TurnFollower`` is its successor
    for riding courses (at 15 m/s in a 30 m bend this one falls).
    """

    def __init__(self, balance: BalanceController, track: Track, *,
                 speeds: tuple[float, ...] = DESIGN_SPEEDS,
                 weights: tuple[float, ...] = PATH_WEIGHTS, preview_time: float = 0.4,
                 integral_limit: float = 2.0) -> None:
        self.balance = balance
        self.parameters = balance.parameters
        self.matrices = balance.matrices
        self.track = track
        self.speeds = np.asarray(speeds, dtype=float)
        q = np.diag([1.0 / s**2 for s in weights[:7]])
        r = np.array([[1.0 / weights[7] ** 2]])
        table = []
        for v in self.speeds:
            a, b = path_state_space(self.parameters, self.matrices, v)
            riccati = solve_continuous_are(a, b, q, r)
            table.append(np.linalg.solve(r, b.T @ riccati)[0])
        self.gain_table = np.array(table)
        self.preview_time = preview_time
        self.integral_limit = integral_limit
        self.integral = 0.0
        self.last: TrackPoint | None = None

    def gains(self, speed: float) -> NDArray[np.float64]:
        """K(v) (7,), interpolated linearly between the design speeds, held beyond them."""
        return np.array([np.interp(speed, self.speeds, self.gain_table[:, k])
                         for k in range(7)])

    def closed_loop_eigenvalues(self, speed: float) -> NDArray[np.complex128]:
        """Eigenvalues of A - B K(v) of the linear path model at ``speed``."""
        a, b = path_state_space(self.parameters, self.matrices, speed)
        return np.linalg.eigvals(a - b @ self.gains(speed)[None, :])

    def benchmark_torque(self, speed: float, state: ArrayLike, curvature: float) -> float:
        """T = T_ss - K(v) (x - x_ss) for a benchmark-axes state (7,) and path curvature."""
        v = max(speed, float(self.speeds[0]))
        roll_ss, steer_ss, torque_ss = steady_turn_for_curvature(
            self.parameters, self.matrices, v, curvature)
        error = np.asarray(state, dtype=float).copy()
        error[0] -= roll_ss
        error[1] -= steer_ss
        self.balance.roll_reference = roll_ss
        return torque_ss - float(self.gains(v) @ error)

    def apply(self, plant: Any) -> None:
        """Apply the steer torque for the coming step from the plant's state and the path."""
        x, y = (float(c) for c in np.asarray(plant.position)[:2])
        speed = plant.speed
        point = self.track.project(x, y)
        self.last = point
        heading_error = wrap_angle(plant.yaw - point.heading)
        self.integral = float(np.clip(self.integral + point.lateral_offset * plant.dt,
                                      -self.integral_limit, self.integral_limit))
        roll_b, steer_b = world_roll_steer_to_benchmark(plant.roll, plant.steer)
        _, steer_rate_b = world_roll_steer_to_benchmark(0.0, plant.steer_rate)
        # World left-positive errors map to benchmark right-positive ones by a sign flip.
        state = [float(roll_b), float(steer_b), plant.roll_rate, float(steer_rate_b),
                 -heading_error, -point.lateral_offset, -self.integral]
        curvature = self.track.curvature_at(point.distance + self.preview_time * speed)
        torque = -self.benchmark_torque(speed, state, curvature)
        self.balance.last_torque = torque
        plant.apply_joint_torque("steer", torque)


@dataclass
class PowerInput:
    """Crank torque P / omega_crank (or on the rear hub without a crank), as a load.

    ``power`` is a constant in W or a function of (time s, distance m) giving W. The crank
    speed has a floor of ``min_rate`` rad/s so the torque stays finite from rest.
    ``work`` accumulates the work done (J), sum of tau omega dt over the steps applied.
    ``coasting`` (set by ``workbench.control.braking.CornerBraking`` while it brakes) stops the drive.
    ``previous_position`` is the rear contact point (x, y) at the last ``apply`` (for
    ``distance``).
    """

    power: float | Callable[[float, float], float]
    min_rate: float = 3.0
    work: float = 0.0
    distance: float = 0.0
    last_power: float = 0.0
    coasting: bool = False
    previous_position: tuple[float, float] | None = field(default=None, repr=False)

    def power_at(self, time: float, distance: float) -> float:
        """Commanded power in W at this time and distance."""
        value = self.power(time, distance) if callable(self.power) else self.power
        if not math.isfinite(value):
            raise ModelError("power must be a finite number of watts", field="power",
                             value=value)
        return float(value)

    def apply(self, plant: Any) -> None:
        """Apply crank (or rear-hub) torque P / omega for the coming step."""
        x, y = np.asarray(plant.position, dtype=float).tolist()[:2]
        if self.previous_position is not None:
            self.distance += math.hypot(x - self.previous_position[0],
                                        y - self.previous_position[1])
        self.previous_position = (x, y)
        power = 0.0 if self.coasting else self.power_at(plant.time, self.distance)
        has_crank = "crank" in getattr(plant, "joints", ("crank",))
        rate = plant.crank_rate if has_crank else plant.rear_wheel_rate
        torque = power / max(rate, self.min_rate)
        plant.apply_joint_torque("crank" if has_crank else "rear_hub", torque)
        self.last_power = torque * rate
        self.work += self.last_power * plant.dt


@dataclass
class SpeedHold:
    """Hold a target speed with a rear-hub torque that drives and brakes (a rider riding to
    a speed rather than a power), as a load.

    A PI law on the speed error e = v_target - v: the force at the road
    F = m (k_p e + k_i integral e) (m the plant's total mass), applied as the hub torque
    F r_rear. ``gain`` k_p (1/s) and ``integral_gain`` k_i (1/s^2) set a first-order speed
    response of time constant about 1 / k_p; the integral carries drag and rolling
    resistance. ``last_power`` is the hub torque times the rear wheel's spin rate (W).
    """

    target: float
    gain: float = 1.0
    integral_gain: float = 0.3
    integral: float = 0.0
    last_power: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.target) and self.target > 0):
            raise ModelError("target speed must be a positive number of m/s",
                             field="target_speed", value=self.target)

    def apply(self, plant: Any) -> None:
        """Apply the rear-hub torque for the coming step."""
        error = self.target - plant.speed
        self.integral += error * plant.dt
        force = plant.total_mass * (self.gain * error + self.integral_gain * self.integral)
        torque = force * plant.model.geometry.rear_wheel_radius
        plant.apply_joint_torque("rear_hub", torque)
        self.last_power = torque * plant.rear_wheel_rate
