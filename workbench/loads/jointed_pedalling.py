"""Loads for the jointed rider (``build_plant(model, rider_joints=True)``, paper §4.1-4.3).

``JointedPedalling``: the tabled pedal forces of ``workbench.rider.pedal_forces`` as the leg
joint torques tau = J_leg^T F that push the pedal with F (they drive the crank through the
linkage of ``workbench.plant.rider_loops``, the reaction goes into the pelvis at the hips).
``LeanJointController``: ``UpperBodyLean``'s lean command as a torque on the lean joint.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from ..components.drivetrain import RPM, AutomaticShifter
from ..core.errors import ModelError
from ..rider.pedal_forces import PedalForces
from .pedalling_rider import MIN_CRANK_RATE, CrankRateShifting

if TYPE_CHECKING:
    from ..plant.plant import BicyclePlant


class JointedPedalling:
    """The pedalling rider on a plant with rider joints: pedal forces as leg joint torques.

    As ``workbench.loads.pedalling_rider.PedallingRider`` (the same pedal-force table,
    normalisation by the mean crank rate over the last revolution, automatic shifter through
    ``plant.set_gear_ratio``) but the forces push the pedals through the jointed legs
    (``RiderConstraints.apply_pedal_table``: ``PedalForces.at``'s forces, each side as
    ``apply_pedal_force``, in one compiled call) and the legs move by the plant's own dynamics.
    After each ``apply``: ``cadence_rpm``, ``mean_rate``, ``crank_torque`` (N m, of the
    table), ``pedal_power`` (W, of the leg torques), ``work`` (J)."""

    def __init__(self, model: Any, power: float | Callable[[float], float], *,
                 shifter: AutomaticShifter | None = None,
                 forces: PedalForces | None = None) -> None:
        if getattr(model, "fit", None) is None:
            raise ModelError("the pedalling rider needs a model with a rider and a bike fit",
                             source=getattr(model, "source", None), field="rider")
        self.power = power
        self.gears = CrankRateShifting(shifter)
        self.shifter = self.gears.shifter
        self.forces = forces if forces is not None else PedalForces()
        self.crank_length = model.fit.crank_length
        self._min_rate = MIN_CRANK_RATE
        self.mean_rate = 0.0
        self.cadence_rpm = 0.0
        self.crank_torque = 0.0
        self.pedal_power = 0.0
        self.work = 0.0

    def apply(self, plant: BicyclePlant) -> None:
        """Shift if needed and apply the pedal forces for the coming step."""
        if plant.rider is None or "crank" not in plant.dof:
            raise ModelError("JointedPedalling needs build_plant(model, rider_joints=True) "
                             "with a crank", field="rider_joints", value=False)
        self.gears.update(plant)
        self.mean_rate = self.gears.mean_rate
        self.cadence_rpm = self.mean_rate / RPM
        power = self.power(plant.time) if callable(self.power) else self.power
        if not math.isfinite(power):
            raise ModelError("power must be a finite number of watts", field="power",
                             value=power)
        table_power, scale = self.forces.normalisation(
            float(power), max(self.mean_rate, self._min_rate), self.crank_length)
        torque, total = 0.0, 0.0
        if scale != 0.0:
            torque, total = plant.rider.apply_pedal_table(
                self.forces.coefficients(table_power), plant.crank_angle, scale,
                self.crank_length)
        self.crank_torque = torque
        self.pedal_power = total
        self.work += total * plant.dt


class LeanJointController:
    """``UpperBodyLean``'s lean servo (paper §4.3: keep the ensemble centre of mass over the
    wheelbase, corrected for centrifugal force) driving the plant's lean joint by a torque.

    As ``workbench.loads.pedalling_rider.UpperBodyLean``: error e = y_c - h v r / g with y_c
    the ensemble centre of mass's offset left of the rear contact (here measured with the
    leaned upper body of the plant), command phi_cmd = k_p e / S clamped to +-``max_lean``
    (S = m_u z_u / M, m_u the leaning mass, z_u its centre's height above the lean axis),
    followed by a reference
    lean phi_r through a second-order servo (``servo_hz``, ``servo_zeta``). The joint tracks
    phi_r by computed torque:

        tau = I (phi_r'' + 2 w_t (phi_r' - phi') + w_t^2 (phi_r - phi)) - m_u g z_u sin(phi + roll)

    (I the upper body's inertia about the lean axis, w_t = 2 pi ``track_hz``; the last term
    cancels the upper body's own gravity moment). ``enabled=False`` tracks phi_r = 0. The
    servo is 1 Hz here (``UpperBodyLean``: 2 Hz): on the jointed road59 rider at 300 W a 2 Hz
    servo cut the roll at the pedalling frequency more (0.15 to 0.03 deg) but set up a
    4.7 Hz roll-steer oscillation with the balance controller; 1 Hz does not."""

    def __init__(self, *, enabled: bool = True, k_p: float = 1.0, servo_hz: float = 1.0,
                 servo_zeta: float = 1.0, max_lean: float = 0.08, track_hz: float = 8.0) -> None:
        self.enabled = enabled
        self.k_p = k_p
        self.omega = 2.0 * math.pi * servo_hz
        self.zeta = servo_zeta
        self.track = 2.0 * math.pi * track_hz
        self.max_lean = max_lean
        self.command = 0.0
        self.error = 0.0
        self.reference = 0.0
        self.reference_rate = 0.0
        self.lean = 0.0
        self._constants: tuple[float, float, float] | None = None

    def _upper_body_constants(self, plant: BicyclePlant) -> tuple[float, float, float]:
        """(S, m_u z_u, I about the lean axis) from the plant's upper-body node."""
        record = plant.built.nodes["upper_body"]
        mass = record.mass
        com = sum(b.mass * np.asarray(b.com) for b in record.bodies) / mass
        arm = com - record.origin
        inertia = sum(b.inertia[0, 0] + b.mass * ((b.com[1] - record.origin[1]) ** 2
                                                    + (b.com[2] - record.origin[2]) ** 2)
                      for b in record.bodies)
        moment = mass * float(arm[2])
        return moment / plant.total_mass, moment, float(inertia)

    def apply(self, plant: BicyclePlant) -> None:
        """Advance the lean servo and apply the joint torque for the coming step."""
        if "lean" not in plant.dof:
            raise ModelError("LeanJointController needs a plant with a lean joint",
                             field="lean_joint", value=False)
        if self._constants is None:
            self._constants = self._upper_body_constants(plant)
        shift, moment, inertia = self._constants
        self.lean = plant.joint_angle("lean")
        rate = plant.joint_rate("lean")
        if self.enabled:
            yaw = plant.yaw
            left = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
            com = plant.centre_of_mass()
            contact = plant.position
            height = float(com[2] - contact[2])
            yaw_rate = float(plant.skeleton.getVelocities()[2])
            self.error = (float((com - contact) @ left)
                          - height * plant.speed * yaw_rate / plant.gravity)
            self.command = max(-self.max_lean, min(self.max_lean,
                                                   self.k_p * self.error / shift))
        else:
            self.command = 0.0
        acceleration = (self.omega ** 2 * (self.command - self.reference)
                        - 2.0 * self.zeta * self.omega * self.reference_rate)
        self.reference_rate += plant.dt * acceleration
        self.reference = max(-self.max_lean, min(self.max_lean,
                                                 self.reference + plant.dt * self.reference_rate))
        torque = (inertia * (acceleration + 2.0 * self.track * (self.reference_rate - rate)
                             + self.track ** 2 * (self.reference - self.lean))
                  - moment * plant.gravity * math.sin(self.lean + plant.roll))
        plant.apply_joint_torque("lean", torque)
