"""The pedalling rider as a plant load: pedal forces drive the cranks, legs move, gears shift.

``PedallingRider(model, power)`` is a load (``apply(plant)``, called before every step) for a
plant built from a model with a rider and a crank joint (``workbench.plant``):

- Pedal forces (paper §4.2): the tabled vertical and horizontal forces of
  ``workbench.rider.pedal_forces`` at the plant's crank angle and the requested power, normalised by
  the mean crank rate of the last revolution (``RevolutionAverage``) so the revolution's mean
  power is the requested power. They act on the
  crank body at the pedal spindles, in the bicycle's axes (the paper did not tilt pedalling
  with the slope, §5.3). Their reaction acts on the rear frame at the saddle top point: a
  seated rider's pelvis bears on the saddle but rocks on it, passing force and little roll
  moment (modelling choice). The downward pedal force, ``HIP_HALF_WIDTH`` x stature beside
  the mid-plane, against its reaction on the mid-plane, is the roll moment that rocks the
  bicycle at the pedalling frequency (paper §4.3).
- Legs driven kinematically: the plant fuses the rider's segments into the rear frame at the
  reference crank angle (zero). This load moves the six leg segments' masses along the
  five-bar linkage solution (``workbench.rider.leg_linkage``) by d'Alembert forces on the rear frame:
  gravity moved from each segment's reference centre of mass to its present one, and the
  inertial force -m a_rel of its motion relative to the frame, a_rel = c''(theta) omega^2 +
  c'(theta) alpha (c(theta) a periodic cubic spline through the linkage solved every 5 deg).
  The changes of the segments' own rotational inertia and the Coriolis and transport terms of
  the frame's rotation are neglected (they are second order in the frame's small roll and yaw
  rates). Jointed legs in DART with loop closures: ``build_plant(model, rider_joints=True)``
  with ``workbench.loads.jointed_pedalling.JointedPedalling``.
- Cadence is not controlled (paper §4.4): it is the plant's crank rate; the gear ratio is set
  by an ``AutomaticShifter`` (``workbench.components.drivetrain``) between steps through
  ``plant.set_gear_ratio``, seeing the cadence averaged over the last revolution (free of the
  pedalling ripple); shift events are in ``shifter.events``. At a shift the remembered crank
  rates are rescaled by the ratio of the ratios, as the crank rate itself jumps.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any, Callable

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline

from ..components.drag import AerodynamicLoad
from ..components.drivetrain import RPM, AutomaticShifter
from ..core.errors import ModelError
from ..model.ensemble import centre_of_pressure, ensemble_mass_properties
from ..rider.body import RiderPose, rider_pose
from ..rider.frontal_area import default_cda
from ..rider.pedal_forces import PedalForces

LEG_SEGMENTS = tuple(f"rider_{part}_{side}" for side in ("right", "left")
                     for part in ("thigh", "shank", "foot"))
"""The rider bodies the load moves with the crank."""


MIN_CRANK_RATE = 2.0
"""Crank rate (rad/s) below which the forces are normalised as if at this rate (a standing
start stays finite)."""

TABLE_STEP_DEG = 5.0


class LegMotion:
    """Leg segment centres of mass against crank angle, world axes of the reference
    configuration: a periodic cubic spline through the linkage solved every 5 deg, sampled
    with its first and second derivatives every ``SAMPLE_DEG`` and interpolated linearly."""

    SAMPLE_DEG = 0.25

    def __init__(self, model: Any) -> None:
        angles = np.radians(np.arange(0.0, 360.0 + 1e-9, TABLE_STEP_DEG))
        poses = [rider_pose(model.rider, model.fit, float(theta)) for theta in angles[:-1]]
        poses.append(poses[0])
        self.masses = np.array([self._body(poses[0], name).mass for name in LEG_SEGMENTS])
        centres = np.array([[self._body(pose, name).com for name in LEG_SEGMENTS]
                            for pose in poses])
        self.reference = centres[0]
        # Pitch of each segment's long axis in its sagittal plane (rad from +x towards +z).
        pitch = np.array([[self._pitch(pose, name) for name in LEG_SEGMENTS] for pose in poses])
        self.pitch_change = CubicSpline(angles, np.unwrap(pitch - pitch[0], axis=0), axis=0,
                                        bc_type="not-a-knot")
        spline = CubicSpline(angles, centres, axis=0, bc_type="periodic")
        samples = np.radians(np.arange(0.0, 360.0 + 1e-9, self.SAMPLE_DEG))
        self._step = math.radians(self.SAMPLE_DEG)
        self._table = np.stack([spline(samples), spline(samples, 1), spline(samples, 2)])

    @staticmethod
    def _body(pose: RiderPose, name: str) -> Any:
        return next(body for body in pose.bodies if body.name == name)

    @staticmethod
    def _pitch(pose: RiderPose, name: str) -> float:
        side = name.rsplit("_", 1)[1]
        leg = pose.legs[side]
        ends = {"thigh": (leg.hip, leg.knee), "shank": (leg.knee, leg.ankle),
                "foot": (leg.heel, leg.toe)}[name.split("_")[1]]
        direction = ends[1] - ends[0]
        return math.atan2(direction[1], direction[0])

    def rotations(self, crank_angle: float) -> NDArray[np.float64]:
        """(6, 3, 3) rotations of the leg segments relative to their reference pose (frame
        axes): about y, turning each long axis by its pitch change."""
        change = self.pitch_change(crank_angle % (2.0 * math.pi))
        c, s = np.cos(change), np.sin(change)
        zero, one = np.zeros_like(c), np.ones_like(c)
        # Turning a direction from +x towards +z by delta is a rotation about y by -delta.
        return np.stack([np.stack([c, zero, -s], axis=1), np.stack([zero, one, zero], axis=1),
                         np.stack([s, zero, c], axis=1)], axis=1)

    def at(self, crank_angle: float) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                               NDArray[np.float64]]:
        """(c, dc/dtheta, d2c/dtheta2), each (6, 3)."""
        position = (crank_angle % (2.0 * math.pi)) / self._step
        index = min(int(position), self._table.shape[1] - 2)
        fraction = position - index
        values = (1.0 - fraction) * self._table[:, index] + fraction * self._table[:, index + 1]
        return values[0], values[1], values[2]


class RevolutionAverage:
    """Mean crank rate over the last revolution, omega_mean = 2 pi / T = sum(omega dt) /
    sum(dt) over the steps covering the last 2 pi of crank angle (the pedalling ripple
    averages out exactly; the lag is half a revolution). Before a full revolution it averages
    what it has."""

    def __init__(self) -> None:
        self._rates: deque[float] = deque()
        self._steps: deque[float] = deque()
        self._angle = 0.0
        self._time = 0.0

    def add(self, rate: float, dt: float) -> float:
        self._rates.append(rate)
        self._steps.append(dt)
        self._angle += rate * dt
        self._time += dt
        while len(self._rates) > 1 and \
                self._angle - self._rates[0] * self._steps[0] >= 2.0 * math.pi:
            self._angle -= self._rates.popleft() * self._steps[0]
            self._time -= self._steps.popleft()
        return self._angle / self._time

    def scale(self, factor: float) -> None:
        """Rescale the remembered rates (a gear change)."""
        self._rates = deque(rate * factor for rate in self._rates)
        self._angle *= factor


class CrankRateShifting:
    """The pedalling rider's gear changes: the mean crank rate over the last revolution
    (``RevolutionAverage``, so the pedalling ripple averages out) fed to an
    ``AutomaticShifter``, which sets ``plant.set_gear_ratio`` when it shifts. At a shift the
    crank rate jumps by the ratio of the ratios, and so does its remembered past. The first
    update puts the gear nearest the band's middle for the present wheel rate."""

    def __init__(self, shifter: AutomaticShifter | None = None) -> None:
        self.shifter = shifter if shifter is not None else AutomaticShifter()
        self.mean_rate = 0.0
        self._revolution = RevolutionAverage()
        self._gear_set = False

    def update(self, plant: Any) -> float:
        """Shift if needed before the coming step; returns this step's crank rate (rad/s)."""
        rate = plant.crank_rate
        if not self._gear_set:
            self.shifter.select_for_wheel_rate(plant.rear_wheel_rate)
            plant.set_gear_ratio(self.shifter.ratio)
            rate = plant.rear_wheel_rate / self.shifter.ratio
            self._gear_set = True
        self.mean_rate = self._revolution.add(rate, plant.dt)
        old_ratio = self.shifter.ratio
        if self.shifter.update(plant.time, self.mean_rate / RPM):
            plant.set_gear_ratio(self.shifter.ratio)
            self._revolution.scale(old_ratio / self.shifter.ratio)
            self.mean_rate *= old_ratio / self.shifter.ratio
        return rate


class PedallingRider:
    """Pedal forces, moving legs and automatic shifting as one plant load (module docstring).

    ``power`` is W, a constant or a function of time (s). After each ``apply``:
    ``cadence_rpm`` and ``mean_rate`` (rpm and rad/s, over the last revolution),
    ``crank_torque`` (N m, of the pedal forces), ``pedal_power`` (W, instantaneous, torque
    times crank rate), ``work`` (J, accumulated).
    """

    def __init__(self, model: Any, power: float | Callable[[float], float], *,
                 shifter: AutomaticShifter | None = None, forces: PedalForces | None = None,
                 move_legs: bool = True) -> None:
        if getattr(model, "rider", None) is None or getattr(model, "fit", None) is None:
            raise ModelError("the pedalling rider needs a model with a rider and a bike fit",
                             source=getattr(model, "source", None), field="rider")
        self.model = model
        self.power = power
        self.gears = CrankRateShifting(shifter)
        self.shifter = self.gears.shifter
        self.forces = forces if forces is not None else PedalForces()
        self.legs = LegMotion(model) if move_legs else None
        fit = model.fit
        pose = rider_pose(model.rider, model.fit, 0.0)
        self.crank_length = fit.crank_length
        self.pedal_y = {side: float(pose.joints[f"pedal_{side}"][1]) for side in ("right", "left")}
        self.bottom_bracket = np.array([fit.bottom_bracket[0], 0.0, fit.bottom_bracket[1]])
        self.saddle = np.array([fit.saddle[0], 0.0, fit.saddle[1]])
        self.mean_rate = 0.0
        self._previous_rate: float | None = None
        self.cadence_rpm = 0.0
        self.crank_torque = 0.0
        self.pedal_power = 0.0
        self.work = 0.0

    def power_at(self, time: float) -> float:
        value = self.power(time) if callable(self.power) else self.power
        if not math.isfinite(value):
            raise ModelError("power must be a finite number of watts", field="power",
                             value=value)
        return float(value)

    def _frame(self, plant: Any) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                          NDArray[np.float64]]:
        transform = plant.rear_frame_node.getWorldTransform()
        origin = plant.built.nodes["rear_frame"].origin
        return transform.rotation(), np.asarray(transform.translation()), origin

    def apply(self, plant: Any) -> None:
        """Apply pedal forces, leg motion and shifting for the coming step."""
        if "crank" not in plant.dof:
            raise ModelError("the pedalling rider needs a plant with a crank joint",
                             field="crank_joint", value=False)
        rate = self.gears.update(plant)
        self.mean_rate = self.gears.mean_rate
        self.cadence_rpm = self.mean_rate / RPM

        rotation, frame_origin, reference_origin = self._frame(plant)

        def world(point: NDArray[np.float64]) -> NDArray[np.float64]:
            return frame_origin + rotation @ (point - reference_origin)

        theta = plant.crank_angle
        power = self.power_at(plant.time)
        load = self.forces.at(theta, power, max(self.mean_rate, MIN_CRANK_RATE),
                              self.crank_length)
        saddle = world(self.saddle)
        frame_force = np.zeros(3)
        frame_moment = np.zeros(3)          # about the saddle point
        for side, force_xz, angle in (("right", load.right, theta),
                                      ("left", load.left, theta + math.pi)):
            pedal = self.bottom_bracket + np.array([
                self.crank_length * math.sin(angle), self.pedal_y[side],
                self.crank_length * math.cos(angle)])
            force = rotation @ np.array([force_xz[0], 0.0, force_xz[1]])
            plant.apply_body_force("crank", force, world(pedal))
            frame_force -= force
        self.crank_torque = load.torque
        self.pedal_power = load.torque * rate
        self.work += self.pedal_power * plant.dt

        if self.legs is not None:
            alpha = 0.0 if self._previous_rate is None else (rate - self._previous_rate) / plant.dt
            self._previous_rate = rate
            centre, first, second = self.legs.at(theta)
            gravity = np.array([0.0, 0.0, -plant.gravity])
            relative = (second * rate * rate + first * alpha) @ rotation.T
            masses = self.legs.masses[:, None]
            moved = frame_origin + (centre - reference_origin) @ rotation.T
            still = frame_origin + (self.legs.reference - reference_origin) @ rotation.T
            forces = masses * (gravity - relative)
            frame_force += forces.sum(axis=0) - masses.sum() * gravity
            frame_moment += (_cross_rows(moved - saddle, forces).sum(axis=0)
                             - _cross_rows(still - saddle, masses * gravity).sum(axis=0))
        plant.apply_body_wrench("rear_frame", frame_force, saddle, frame_moment)


def _cross_rows(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise a x b for (k, 3) arrays, written out (np.cross is slow on small arrays)."""
    return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1], a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)


UPPER_BODY = ("rider_torso", "rider_shoulders", "rider_head")
"""The rider bodies that lean about the longitudinal axis (paper §4.3: torso to pelvis)."""


class UpperBodyLean:
    """Upper-body lean about the longitudinal axis keeping the ensemble centre of mass over
    the wheelbase, corrected for centrifugal force (paper §4.3), as a plant load.

    Error: e = y_c - h v r / g, with y_c the ensemble centre of mass's horizontal offset to the
    left of the rear contact along the heading, h its height, v the speed and r the yaw rate
    (the offset a steady turn needs for gravity and centrifugal force to resolve onto the
    contact line). A lean phi (positive to the right) shifts the ensemble centre of mass by
    -S phi, S = sum m_j z_j / M (z_j each leaning segment's height above the lean axis), so
    the PID command is phi_cmd = (k_p e + k_i int e + k_d e') / S, clamped to
    ``max_lean`` (the hands stay on the bar, ``workbench.rider.body``). The lean follows the
    command as a second-order servo (natural frequency ``servo_hz``, damping ``servo_zeta``),
    standing in for the PID-driven lean joint of the paper.

    The plant fuses the upper body into the rear frame unleaned, so the lean acts through
    d'Alembert forces on the rear frame, as the legs do in ``PedallingRider``: gravity moved to
    each segment's leaned centre of mass, -m a_rel of its motion about the lean axis, and
    -I_xx phi'' of its own rotation. ``enabled=False`` holds the lean at zero (no forces).
    After each ``apply``: ``lean``, ``lean_rate`` (rad, rad/s), ``error`` (m).
    """

    def __init__(self, model: Any, *, enabled: bool = True, k_p: float = 1.0,
                 k_i: float = 0.0, k_d: float = 0.0, servo_hz: float = 2.0,
                 servo_zeta: float = 1.0, max_lean: float = 0.08) -> None:
        if getattr(model, "rider", None) is None or getattr(model, "fit", None) is None:
            raise ModelError("the upper-body lean needs a model with a rider and a bike fit",
                             source=getattr(model, "source", None), field="rider")
        pose = rider_pose(model.rider, model.fit, 0.0)
        bodies = [body for body in pose.bodies if body.name in UPPER_BODY]
        self.masses = np.array([body.mass for body in bodies])
        self.centres = np.array([body.com for body in bodies])
        self.axis_point = pose.lean_axis_point
        self.spin_inertia = float(sum(body.inertia[0, 0] for body in bodies))
        self.enabled = enabled
        self.gains = (k_p, k_i, k_d)
        self.omega = 2.0 * math.pi * servo_hz
        self.zeta = servo_zeta
        self.max_lean = max_lean
        total = sum(body.mass for body in model.bodies)
        self.shift_per_radian = float(self.masses @ (self.centres[:, 2] - self.axis_point[2])
                                      ) / total
        self.lean = 0.0
        self.lean_rate = 0.0
        self.error = 0.0
        self._integral = 0.0
        self._previous_error: float | None = None

    def leaned_centres(self, lean: float) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                                   NDArray[np.float64]]:
        """(c, dc/dphi, d2c/dphi2) of the leaning segments at lean ``phi`` (rad, positive to
        the right): their centres of mass (n, 3) in the reference frame's axes and the first
        and second derivatives with respect to the lean, c = o + Rx(phi) (c0 - o) about the
        lean axis point o (paper §4.3), used for the d'Alembert forces and for drawing."""
        c, s = math.cos(lean), math.sin(lean)
        d = self.centres - self.axis_point
        y, z = d[:, 1], d[:, 2]
        zero = np.zeros_like(y)
        position = self.axis_point + np.stack([d[:, 0], c * y - s * z, s * y + c * z], axis=1)
        first = np.stack([zero, -s * y - c * z, c * y - s * z], axis=1)
        second = np.stack([zero, -c * y + s * z, -s * y - c * z], axis=1)
        return position, first, second

    def apply(self, plant: Any) -> None:
        """Update the lean servo and apply its forces for the coming step."""
        if not self.enabled:
            return
        yaw = plant.yaw
        left = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
        com = np.asarray(plant.centre_of_mass(), dtype=float)
        rotation = plant.rear_frame_node.getWorldTransform().rotation()
        height = float(com[2] - plant.position[2])
        offset = float((com - plant.position) @ left) - self.shift_per_radian * self.lean
        yaw_rate = float(plant.skeleton.getVelocities()[2])
        self.error = offset - height * plant.speed * yaw_rate / plant.gravity
        self._integral += self.error * plant.dt
        derivative = 0.0 if self._previous_error is None else \
            (self.error - self._previous_error) / plant.dt
        self._previous_error = self.error
        k_p, k_i, k_d = self.gains
        command = (k_p * self.error + k_i * self._integral + k_d * derivative) \
            / self.shift_per_radian
        command = max(-self.max_lean, min(self.max_lean, command))
        acceleration = (self.omega ** 2 * (command - self.lean)
                        - 2.0 * self.zeta * self.omega * self.lean_rate)
        self.lean_rate += plant.dt * acceleration
        self.lean = max(-self.max_lean, min(self.max_lean, self.lean + plant.dt * self.lean_rate))

        transform = plant.rear_frame_node.getWorldTransform()
        frame_origin = np.asarray(transform.translation())
        reference_origin = plant.built.nodes["rear_frame"].origin
        position, first, second = self.leaned_centres(self.lean)
        relative = (second * self.lean_rate ** 2 + first * acceleration) @ rotation.T
        moved = frame_origin + (position - reference_origin) @ rotation.T
        still = frame_origin + (self.centres - reference_origin) @ rotation.T
        gravity = np.array([0.0, 0.0, -plant.gravity])
        masses = self.masses[:, None]
        forces = masses * (gravity - relative)
        point = frame_origin + rotation @ (self.axis_point - reference_origin)
        force = forces.sum(axis=0) - masses.sum() * gravity
        moment = (_cross_rows(moved - point, forces).sum(axis=0)
                  - _cross_rows(still - point, masses * gravity).sum(axis=0)
                  - self.spin_inertia * acceleration * rotation[:, 0])
        plant.apply_body_wrench("rear_frame", force, point, moment)


RIDE_COLUMNS = ("t", "x", "y", "speed", "roll", "steer", "lean", "crank_angle",
                "cadence_rpm", "gear", "gear_ratio", "shift", "crank_torque", "pedal_power")
"""Columns of a pedalling ride (``workbench.experiments.pedalling_rides``): SI units, angles
in rad (world sense), cadence in rpm over
the last revolution, ``gear`` as "53x17", ``shift`` True on the step a shift happened."""


def rider_drag(model: Any) -> Any:
    """The aerodynamic load of a model with a rider: the rider's default CdA by posture
    (``workbench.rider.frontal_area.default_cda``, Bassett 1999 / Heil 2002) applied at the centre of
    pressure of ``workbench.model.ensemble``, its height above the ensemble centre of mass."""
    cop_height = float(centre_of_pressure(model.bodies)[2]
                       - ensemble_mass_properties(model.bodies).com[2])
    return AerodynamicLoad(cda=default_cda(model.rider.mass_kg, model.rider.height_m,
                                           model.rider.posture), cop_height=cop_height)


def rider_body_poses(plant: Any, rider: PedallingRider,
                     lean: UpperBodyLean | None = None
                     ) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """``plant.body_poses()`` with the rider's moving parts where the loads have put them:
    the leg segments at the present crank angle and the upper body at the present lean
    ({body name: (centre of mass in world axes, rotation relative to the reference)}), for
    drawing the pedalling rider."""
    poses = plant.body_poses()
    transform = plant.rear_frame_node.getWorldTransform()
    frame_rotation = transform.rotation()
    frame_origin = np.asarray(transform.translation())
    reference_origin = plant.built.nodes["rear_frame"].origin
    if rider.legs is not None:
        centres = rider.legs.at(plant.crank_angle)[0]
        rotations = rider.legs.rotations(plant.crank_angle)
        for k, name in enumerate(LEG_SEGMENTS):
            poses[name] = (frame_origin + frame_rotation @ (centres[k] - reference_origin),
                           frame_rotation @ rotations[k])
    if lean is not None and lean.enabled:
        centres = lean.leaned_centres(lean.lean)[0]
        c, s = math.cos(lean.lean), math.sin(lean.lean)
        roll = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
        for k, name in enumerate(UPPER_BODY):
            poses[name] = (frame_origin + frame_rotation @ (centres[k] - reference_origin),
                           frame_rotation @ roll)
    return poses
