"""The tyre contact load: the plant's ground forces in ``contact="tyre"`` mode.

Before every step, for each wheel, it reads the knife-edge contact kinematics from
``BicyclePlant.wheel_contacts()`` (contact point, road normal, the wheel's forward and lateral
directions in the road plane, the velocity of the wheel's material point at the contact, spin
rate, camber, penetration), evaluates ``workbench.components.tyre.tyre_forces`` and applies the result to
the wheel body with ``apply_body_force``:

- the resultant F_x forward + F_y lateral + F_z normal at the contact point shifted by the
  rolling-resistance offset (Crr r ahead) and the camber offset (crown sin(gamma) to the lean
  side), which gives the rolling-resistance and overturning moments;
- the aligning moment M_z about the normal as a torque M_z n on the wheel (one
  ``apply_body_wrench`` with the force).

Kinematic inputs (paper §6.2, eq. 4): the lateral slip velocity V_y is the material contact
velocity along ``lateral`` (zero is the rolling constraint), the longitudinal slip velocity its
component along ``forward``, the travel speed V_x = spin rate x r + slip velocity (the wheel
centre's forward speed), the penetration rate -v . n.

The load also keeps what the experiments plot: per wheel the last ``TyreForces`` and the
lateral slip velocity, and per step the power of all tyre forces on the wheels
(``power``, negative when they dissipate), used by the energy balance.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from ..components.tyre import (
    TyreForces,
    TyreParameters,
    TyreState,
    tyre_forces,
    tyres_from_model_sections,
)

def _dot(a: Sequence[float], b: Sequence[float]) -> float:
    """a . b of two 3-vectors as Python floats (numpy costs microseconds a call on 3
    elements; its OpenBLAS dot fuses multiply-adds, so the two differ in the last bit)."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a: Sequence[float], b: Sequence[float]) -> list[float]:
    """a x b of two 3-vectors as Python floats."""
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


class TyreContactLoad:
    """Both tyres as a plant load (``plant.add_load(TyreContactLoad(plant.model))``).

    ``rear`` and ``front`` default to the model's ``[tyres]`` table (``TyreParameters``
    defaults where it is absent). After each ``apply``: ``forces[wheel]`` (``TyreForces``),
    ``lateral_slip_velocity[wheel]`` (m/s, contact sliding to the left positive) and
    ``power`` (W, the total power of the tyre forces on the wheel bodies).
    It runs after the plant's force loads (``phase = "contact"``): the longitudinal slip is
    implicit in the wheel's spin and takes the hub torques of the step
    (``BicyclePlant.wheel_spin_torque``).
    """

    phase = "contact"

    def __init__(self, model: Any = None, *, rear: TyreParameters | None = None,
                 front: TyreParameters | None = None, static_lateral_load: bool = True
                 ) -> None:
        if rear is None or front is None:
            sections = getattr(model, "sections", {}) if model is not None else {}
            source = getattr(model, "source", None)
            model_rear, model_front = tyres_from_model_sections(sections, source=source)
            rear = rear or model_rear
            front = front or model_front
        self.parameters = {"rear": rear, "front": front}
        self.states = {"rear": TyreState(), "front": TyreState()}
        self.forces: dict[str, TyreForces] = {}
        self.lateral_slip_velocity = {"rear": 0.0, "front": 0.0}
        self.power = 0.0
        self.power_parts = {"rolling": 0.0, "slip": 0.0, "vertical": 0.0}
        self._spin_mass: dict[str, float] = {}
        self.static_lateral_load = static_lateral_load
        self._static_load: dict[str, float | None] = {}

    def static_loads(self, plant: Any) -> dict[str, float | None]:
        """{"rear": N, "front": N}: the static wheel loads from the benchmark's mass
        distribution when ``static_lateral_load`` (the paper's §6.4 assumption that the
        lateral stiffnesses use the static load), else None for each wheel.

        F_front = m g x_T / w, F_rear = m g - F_front, with m the total mass and x_T its centre
        of mass ahead of the rear contact (Meijaard 2007 eq. A 4). Computed once per load;
        the linearisations also start their equilibrium search from these loads' tyre
        deflections F / k.
        """
        if not self._static_load:
            if not self.static_lateral_load:
                self._static_load = {"rear": None, "front": None}
            else:
                b = plant.model.benchmark
                total = b.mR + b.mB + b.mH + b.mF
                x_t = (b.xB * b.mB + b.xH * b.mH + b.w * b.mF) / total
                front = total * b.g * x_t / b.w
                self._static_load = {"rear": total * b.g - front, "front": front}
        return self._static_load

    def _spin_masses(self, plant: Any) -> dict[str, float]:
        """I_spin / r^2 of each wheel (kg): the inertia the longitudinal slip acts on."""
        if not self._spin_mass:
            b = plant.model.benchmark
            self._spin_mass = {"rear": b.IRyy / b.rR**2, "front": b.IFyy / b.rF**2}
        return self._spin_mass

    def reset(self) -> None:
        """Forget the lag states (call after ``plant.reset``)."""
        self.states = {"rear": TyreState(), "front": TyreState()}

    def apply(self, plant: Any) -> None:
        """Compute and apply both tyres' forces for the coming step."""
        self.apply_for(plant, plant.dt)

    def _inputs(self, plant: Any, contact: Any) -> dict[str, float]:
        """The kinematic inputs of ``tyre_forces`` for one contact (see the module doc)."""
        return self._kinematics(plant, contact)[0]

    @staticmethod
    def _kinematics(plant: Any, contact: Any) -> tuple[dict[str, float], list[float],
                                                       list[float], list[float], list[float]]:
        """The inputs of ``tyre_forces`` and the contact's velocity, forward, lateral and
        normal directions as Python floats (each array read once)."""
        radius = plant.wheel_radius[contact.wheel]
        velocity = contact.contact_velocity.tolist()
        forward = contact.forward.tolist()
        lateral = contact.lateral.tolist()
        normal = contact.normal.tolist()
        slip_forward = _dot(velocity, forward)
        travel = contact.spin_rate * radius + slip_forward
        inputs = dict(v_forward=travel, v_lateral=_dot(velocity, lateral),
                      slip_velocity_forward=slip_forward, camber=contact.camber,
                      penetration=contact.penetration,
                      penetration_rate=-_dot(velocity, normal), wheel_radius=radius,
                      spin_sign=math.tanh(travel / 0.1))
        return inputs, velocity, forward, lateral, normal

    def steady_lag_targets(self, plant: Any) -> dict[str, tuple[float, float, float]]:
        """Per wheel: (steady slip force, steady slip aligning moment, |V_x| / sigma), the
        targets and rate of the relaxation lags x' = (x_ss - x) |V_x| / sigma at the plant's
        current state (for linearising the tyre plant)."""
        static_load = self.static_loads(plant)
        targets = {}
        for contact in plant.wheel_contacts():
            p = self.parameters[contact.wheel]
            inputs = self._inputs(plant, contact)
            steady = tyre_forces(p.with_changes(relaxation_length=0.0), TyreState(),
                                 dt=0.0, static_load=static_load[contact.wheel], **inputs)
            rate = (abs(inputs["v_forward"]) / p.relaxation_length
                    if p.relaxation_length > 0 else math.inf)
            targets[contact.wheel] = (steady.slip_force, steady.slip_aligning_moment, rate)
        return targets

    def apply_for(self, plant: Any, dt: float) -> None:
        """Compute and apply both tyres' forces, advancing the lags by ``dt`` (0: hold them,
        as a linearisation wants).

        Per wheel, with f, l, n the contact's forward, lateral and normal directions, p its
        point, F the ``tyre_forces`` result and omega the wheel's angular velocity:
        force F_x f + F_y l + F_z n at p + e (e = a_f f + a_l l, the rolling-resistance and
        camber offsets), the aligning moment as the torque M_z n (one wrench a wheel);
        powers: rolling F . (omega x e), slip F . v - F_z v_n plus the aligning moment's
        M_z n . omega, vertical F_z v_n (v the material contact velocity, v_n = v . n). The 3-vectors are Python floats: for two wheels that is a
        fraction of the cost of numpy's per-call overhead on 3-element arrays.
        """
        total_power = 0.0
        rolling_power = slip_power = vertical_power = 0.0
        spin_mass = self._spin_masses(plant)
        static_load = self.static_loads(plant)
        radii = plant.wheel_radius
        for contact in plant.wheel_contact_values():
            wheel = contact.wheel
            radius = radii[wheel]
            vx, vy, vz = contact.contact_velocity
            f0, f1, f2 = contact.forward
            l0, l1, l2 = contact.lateral
            n0, n1, n2 = contact.normal
            slip_forward = vx * f0 + vy * f1 + vz * f2
            travel = contact.spin_rate * radius + slip_forward
            v_lateral = vx * l0 + vy * l1 + vz * l2
            normal_velocity = vx * n0 + vy * n1 + vz * n2
            forces = tyre_forces(self.parameters[wheel], self.states[wheel],
                                 v_forward=travel, v_lateral=v_lateral,
                                 slip_velocity_forward=slip_forward, camber=contact.camber,
                                 penetration=contact.penetration,
                                 penetration_rate=-normal_velocity, wheel_radius=radius,
                                 spin_sign=math.tanh(travel / 0.1), dt=dt,
                                 slip_mass=spin_mass[wheel],
                                 spin_torque=plant.wheel_spin_torque(wheel),
                                 static_load=static_load[wheel])
            self.forces[wheel] = forces
            self.lateral_slip_velocity[wheel] = v_lateral
            fz = forces.vertical_force
            if fz <= 0.0:
                continue
            fx, fy = forces.longitudinal_force, forces.lateral_force
            a_f, a_l = forces.application_forward, forces.application_lateral
            force = (fx * f0 + fy * l0 + fz * n0, fx * f1 + fy * l1 + fz * n1,
                     fx * f2 + fy * l2 + fz * n2)
            offset = (a_f * f0 + a_l * l0, a_f * f1 + a_l * l1, a_f * f2 + a_l * l2)
            c0, c1, c2 = contact.point
            point = [c0 + offset[0], c1 + offset[1], c2 + offset[2]]
            # Aligning moment M_z n as a torque (the couple of two forces +-c, arm f apart,
            # c = (M_z / arm) l, that the load applied before: arm f x c = M_z n).
            mz = forces.aligning_moment
            plant.apply_body_wrench(contact.body, force, point, (mz * n0, mz * n1, mz * n2))
            omega = contact.angular_velocity
            rolling = _dot(force, _cross(omega, offset))
            slip = (force[0] * vx + force[1] * vy + force[2] * vz) - fz * normal_velocity
            vertical = fz * normal_velocity
            couple_power = mz * (omega[0] * n0 + omega[1] * n1 + omega[2] * n2)
            rolling_power += rolling
            slip_power += slip + couple_power
            vertical_power += vertical
            total_power += rolling + slip + vertical + couple_power
        self.power = total_power
        self.power_parts = {"rolling": rolling_power, "slip": slip_power,
                            "vertical": vertical_power}
