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
from dataclasses import replace
from typing import Any

import numpy as np

from ..components.tyre import (
    TyreForces,
    TyreParameters,
    TyreState,
    tyre_forces,
    tyres_from_model_sections,
)
from ..components.tyre_kernel import forces_record, parameter_array
from .tyre_kernel import LATERAL_SLIP, TOUCHING, empty_outputs, tyre_pair

WHEELS = ("rear", "front")


def _dot(a: Sequence[float], b: Sequence[float]) -> float:
    """a . b of two 3-vectors as Python floats (numpy costs microseconds a call on 3
    elements; its OpenBLAS dot fuses multiply-adds, so the two differ in the last bit)."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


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
        self._forces: dict[str, TyreForces] = {}
        self._force_values: list[list[float]] | None = None
        self.lateral_slip_velocity = {"rear": 0.0, "front": 0.0}
        self.power = 0.0
        self.power_parts = {"rolling": 0.0, "slip": 0.0, "vertical": 0.0}
        self._spin_mass: dict[str, float] = {}
        self.static_lateral_load = static_lateral_load
        self._static_load: dict[str, float | None] = {}
        self._arrays: tuple[Any, ...] | None = None
        self._steady: dict[str, tuple[TyreParameters, TyreParameters]] = {}
        """Per wheel: (its parameters, the same without relaxation) for
        ``steady_lag_targets``, made once per parameters."""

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
            kept = self._steady.get(contact.wheel)
            if kept is None or kept[0] is not p:
                kept = self._steady[contact.wheel] = (p, replace(p, relaxation_length=0.0))
            steady = tyre_forces(kept[1], TyreState(),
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
        M_z n . omega, vertical F_z v_n (v the material contact velocity, v_n = v . n). Both
        wheels in one compiled call (``tyre_kernel.tyre_pair``, the same operations in the
        same order as ``tyre_forces`` on floats) on the plant's contact rows
        (``wheel_contact_array``); the wrenches go to ``apply_origin_wrench``.
        """
        arrays = self._arrays
        if arrays is None or arrays[0] is not self.parameters["rear"] or (
                arrays[1] is not self.parameters["front"]):
            arrays = self._arrays = self.kernel_arrays(plant)
        _, _, parameters, radii, slip_masses, static_loads, lags, spin, forces, wrenches, \
            outputs = arrays
        rear, front = self.states["rear"], self.states["front"]
        lags[0, 0], lags[0, 1] = rear.slip_force, rear.slip_aligning_moment
        lags[1, 0], lags[1, 1] = front.slip_force, front.slip_aligning_moment
        spin[0] = plant.wheel_spin_torque("rear")
        spin[1] = plant.wheel_spin_torque("front")
        tyre_pair(plant.wheel_contact_array(), radii, parameters, lags, slip_masses, spin,
                  static_loads, dt, forces, wrenches, outputs)
        (rear.slip_force, rear.slip_aligning_moment), (
            front.slip_force, front.slip_aligning_moment) = lags.tolist()
        total_power = rolling_power = slip_power = vertical_power = 0.0
        self._force_values = forces.tolist()
        for wheel, wrench, out in zip(WHEELS, wrenches.tolist(), outputs.tolist()):
            self.lateral_slip_velocity[wheel] = out[LATERAL_SLIP]
            if out[TOUCHING] == 0.0:
                continue
            plant.apply_origin_wrench(f"{wheel}_wheel", *wrench)
            rolling, slip, vertical, couple_power = out[:4]
            rolling_power += rolling
            slip_power += slip + couple_power
            vertical_power += vertical
            total_power += rolling + slip + vertical + couple_power
        self.power = total_power
        self.power_parts = {"rolling": rolling_power, "slip": slip_power,
                            "vertical": vertical_power}

    def record_step(self, lags: list[list[float]], forces: list[list[float]],
                    outputs: list[list[float]], power: float,
                    parts: dict[str, float]) -> None:
        """Take a step's results computed elsewhere (the road rig's compiled step,
        ``control.rig_step``, with ``tyre_pair``'s arrays): the lag states (rear, front:
        slip force, slip aligning moment), the force and output rows, the total power and
        its ``power_parts``."""
        (rear, front) = self.states["rear"], self.states["front"]
        (rear.slip_force, rear.slip_aligning_moment), (
            front.slip_force, front.slip_aligning_moment) = lags
        self._force_values = forces
        for wheel, out in zip(WHEELS, outputs):
            self.lateral_slip_velocity[wheel] = out[LATERAL_SLIP]
        self.power = power
        self.power_parts = parts

    @property
    def forces(self) -> dict[str, TyreForces]:
        """{wheel: ``TyreForces``} of the last ``apply`` (empty before the first), built
        from the kernel's values when first asked for after each ``apply``."""
        if self._force_values is not None:
            self._forces = {wheel: forces_record(values)
                            for wheel, values in zip(WHEELS, self._force_values)}
            self._force_values = None
        return self._forces

    def kernel_arrays(self, plant: Any) -> tuple[Any, ...]:
        """The parameters and buffers of ``tyre_kernel.tyre_pair`` (rear row, front row),
        kept while ``parameters`` holds the same two objects: (rear and front parameters,
        parameter rows, radii, spin masses, static loads (NaN for none), lag states, spin
        torques, forces, wrenches, outputs)."""
        rear, front = self.parameters["rear"], self.parameters["front"]
        spin_mass = self._spin_masses(plant)
        static_load = self.static_loads(plant)
        return (rear, front, np.array([parameter_array(rear), parameter_array(front)]),
                np.array([plant.wheel_radius[w] for w in WHEELS]),
                np.array([spin_mass[w] for w in WHEELS]),
                np.array([math.nan if static_load[w] is None else static_load[w]
                          for w in WHEELS]),
                np.zeros((2, 2)), np.zeros(2), *empty_outputs())
