"""The one column vocabulary of a run's DataFrame, and the sampling of one row.

Every run records the plant's columns (``PLANT_COLUMNS``); a run with a rider, steering,
tyres or pedalling adds the columns of ``RIDER_COLUMNS``, ``STEERING_COLUMNS``,
``TYRE_COLUMNS`` and ``PEDALLING_COLUMNS``. SI units, angles in rad (world sense: roll
positive leaning right, steer and yaw positive turning left). ``docs/run_columns.md`` is the
table. Contact forces are the ground's force on each wheel on its contact frame (normal,
lateral to the left, longitudinal forward): the rolling constraints' forces, or in tyre mode
the tyre load's of the last step (NaN before the first).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

WHEELS = ("rear", "front")

PLANT_COLUMNS = ("t", "x", "y", "z", "distance", "yaw", "roll", "steer", "pitch", "speed",
                 "roll_rate", "steer_rate", "rear_wheel_rate", "front_wheel_rate",
                 "crank_rate", "crank_angle",
                 "rear_normal_force", "rear_lateral_force", "rear_longitudinal_force",
                 "front_normal_force", "front_lateral_force", "front_longitudinal_force",
                 "kinetic_energy", "potential_energy")
"""Recorded in every run."""

RIDER_COLUMNS = ("power", "hold_power", "drag_force", "gear")
"""A rider on the crank power: power of the power input (W), of a speed hold or brakes (W),
the drag force's size (N), the gear ("53x17")."""

STEERING_COLUMNS = ("steer_torque", "lean_reference", "lateral_error")
"""A steering controller: its steer torque (N m), the lean it aims for (rad), the rear
contact's distance left of the line (m, NaN without a line)."""

TYRE_PARTS = ("slip_angle", "camber", "slip_force", "camber_force", "aligning_moment",
              "lateral_slip_velocity", "heading")
TYRE_COLUMNS = tuple(f"{wheel}_{part}" for wheel in WHEELS for part in TYRE_PARTS)
"""Tyres: slip angle and camber (rad), the lateral force's slip and camber parts (N), the
aligning moment (N m), the contact's lateral slip velocity (m/s) and the wheel's heading
(rad, from its contact's forward direction)."""

PEDALLING_COLUMNS = ("lean", "cadence_rpm", "gear", "gear_ratio", "shift", "crank_torque",
                     "pedal_power", "loop_error")
"""A pedalling rider: upper-body lean (rad), cadence over the last revolution (rpm), gear,
gear ratio, True on the row of a shift, crank torque (N m), pedal power (W), and for the
jointed rider the largest foot-pedal or hand-bar gap (m)."""

COLUMNS = tuple(dict.fromkeys(PLANT_COLUMNS + RIDER_COLUMNS + STEERING_COLUMNS
                              + TYRE_COLUMNS + PEDALLING_COLUMNS))
"""The whole vocabulary, in the order a frame's columns come."""


def plant_row(plant: Any, tyres: Any, distance: float) -> dict[str, Any]:
    """``PLANT_COLUMNS`` from the plant's current state (``tyres``: the tyre load or None)."""
    x, y, z = (float(v) for v in plant.position)
    row: dict[str, Any] = {
        "t": plant.time, "x": x, "y": y, "z": z, "distance": distance, "yaw": plant.yaw,
        "roll": plant.roll, "steer": plant.steer, "pitch": plant.pitch, "speed": plant.speed,
        "roll_rate": plant.roll_rate, "steer_rate": plant.steer_rate,
        "rear_wheel_rate": plant.rear_wheel_rate, "front_wheel_rate": plant.front_wheel_rate,
        "crank_rate": plant.crank_rate, "crank_angle": plant.crank_angle}
    if tyres is None:
        forces = plant.contact_forces()
        wheels = {contact.wheel: (float(forces[contact.wheel] @ contact.normal),
                                  float(forces[contact.wheel] @ contact.lateral),
                                  float(forces[contact.wheel] @ contact.forward))
                  for contact in plant.wheel_contacts()}
    else:  # the tyre load's forces of the last step (no contact geometry needed)
        wheels = {}
        for wheel in WHEELS:
            tyre = tyres.forces.get(wheel)
            wheels[wheel] = ((tyre.vertical_force, tyre.lateral_force, tyre.longitudinal_force)
                             if tyre else (math.nan, math.nan, math.nan))
    for wheel, (normal, lateral, longitudinal) in wheels.items():
        row[f"{wheel}_normal_force"] = normal
        row[f"{wheel}_lateral_force"] = lateral
        row[f"{wheel}_longitudinal_force"] = longitudinal
    row["kinetic_energy"] = plant.kinetic_energy()
    row["potential_energy"] = plant.potential_energy()
    return row


def tyre_row(plant: Any, tyres: Any) -> dict[str, float]:
    """``TYRE_COLUMNS`` from the tyre load's last step (NaN before the first)."""
    row: dict[str, float] = {}
    for wheel in WHEELS:
        forces = tyres.forces.get(wheel)
        for part in TYRE_PARTS[:5]:
            row[f"{wheel}_{part}"] = getattr(forces, part) if forces else math.nan
        row[f"{wheel}_lateral_slip_velocity"] = tyres.lateral_slip_velocity[wheel]
    for contact in plant.wheel_contact_values():  # floats: no per-sample arrays
        forward = contact.forward
        row[f"{contact.wheel}_heading"] = math.atan2(forward[1], forward[0])
    return row


def rig_row(rig: Any, distance: float) -> dict[str, Any]:
    """One row of the vocabulary for a ``workbench.scenario.build.Rig``."""
    plant = rig.plant
    row = plant_row(plant, rig.tyres, distance)
    if rig.power is not None:
        row["power"] = rig.power.last_power
        row["hold_power"] = sum(float(getattr(load, "last_power", 0.0)) for load in rig.extra)
    if rig.aero is not None:
        row["drag_force"] = float(np.linalg.norm(rig.aero.force))
    if rig.gears is not None:
        row["gear"] = rig.gears.gear
    if rig.balance is not None:
        row["steer_torque"] = rig.steer_torque
        row["lean_reference"] = rig.balance.roll_reference
        last = getattr(rig.follower, "last", None)
        row["lateral_error"] = last.lateral_offset if last is not None else math.nan
    if rig.tyres is not None:
        row.update(tyre_row(plant, rig.tyres))
    if rig.pedalling is not None:
        rider = rig.pedalling
        jointed = rig.scenario.rider.pedalling == "jointed"
        row.update({"lean": plant.joint_angle("lean") if jointed else rig.lean.lean,
                    "cadence_rpm": rider.cadence_rpm, "gear": str(rider.shifter.gear),
                    "gear_ratio": plant.gear_ratio, "crank_torque": rider.crank_torque,
                    "pedal_power": rider.pedal_power})
        if jointed:
            row["loop_error"] = plant.rider.loop_error()
    return row


def ordered(columns: Any) -> list[str]:
    """``columns`` in the vocabulary's order (unknown ones last, as they came)."""
    known = [c for c in COLUMNS if c in columns]
    return known + [c for c in columns if c not in COLUMNS]
