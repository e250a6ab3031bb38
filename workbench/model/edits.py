"""Model edits a scenario names: a total mass, a rider mass (trail and head angle are
``workbench.model.geometry.adjust_geometry``).

Both scale bodies by one factor f (mass and inertia tensor together: a uniform density change,
so each body's centre of mass stays put and I scales with m), then lump the bodies again into
the benchmark parameters (``workbench.model.lumping.lump_bodies``).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..core.errors import ModelError
from .files import Model
from .lumping import lump_bodies

SCALED_GROUPS = ("rear_frame", "rider")
"""The body groups ``with_total_mass`` scales to reach a total mass."""


def with_total_mass(model: Model, mass: float) -> Model:
    """The model with rear frame and rider scaled to make the total mass ``mass`` (kg).

    Every body of the rear-frame and rider groups gets its mass and inertia multiplied by one
    factor f = (m - m_fixed) / m_scaled, where m_fixed is the mass of the wheels, front frame
    and cranks, which stay as they are. The group's centre of mass stays put. A model built
    from bodies gets its benchmark form lumped again from the scaled bodies
    (``lumping.lump_bodies``); in a benchmark-form model B is the rear frame, so mB and IB
    scale by f.
    """
    if not (math.isfinite(mass) and mass > 0):
        raise ModelError("total mass must be a positive number of kg", field="mass",
                         value=mass)
    scaled = [body.group in SCALED_GROUPS for body in model.bodies]
    fixed = sum(body.mass for body, scale in zip(model.bodies, scaled) if not scale)
    if mass <= fixed:
        raise ModelError(f"total mass must exceed the wheels, front frame and cranks "
                         f"({fixed:.2f} kg)", field="mass", value=mass)
    factor = (mass - fixed) / sum(body.mass for body, scale in zip(model.bodies, scaled)
                                  if scale)
    bodies = tuple(replace(body, mass=body.mass * factor,
                           inertia=np.asarray(body.inertia) * factor) if scale else body
                   for body, scale in zip(model.bodies, scaled))
    b = model.benchmark
    if model.form == "bodies":
        benchmark = lump_bodies(bodies, model.geometry, g=b.g, source=model.source)
    else:
        benchmark = b.replace(mB=b.mB * factor, IBxx=b.IBxx * factor, IByy=b.IByy * factor,
                              IBzz=b.IBzz * factor, IBxz=b.IBxz * factor)
    return replace(model, benchmark=benchmark, bodies=bodies)


def rider_mass_of(model: Model) -> float | None:
    """The mass (kg) of the model's rider, or None for a model without one."""
    rider = getattr(model, "rider", None)
    return None if rider is None else float(rider.mass_kg)


def with_rider_mass(model: Model, mass: float) -> Model:
    """The model with its rider's segments scaled to ``mass`` kg in all: every rider body's
    mass and inertia multiplied by f = mass / m_rider, then lumped again."""
    riders = [b for b in model.bodies if b.group == "rider"]
    current = sum(b.mass for b in riders)
    if not riders or current <= 0.0:
        raise ModelError("the model has no rider bodies to scale", field="rider_mass",
                         value=mass)
    factor = float(mass) / current
    bodies = tuple(replace(b, mass=b.mass * factor, inertia=np.asarray(b.inertia) * factor)
                   if b.group == "rider" else b for b in model.bodies)
    benchmark = lump_bodies(bodies, model.geometry, g=model.benchmark.g, source=model.source)
    return replace(model, bodies=bodies, benchmark=benchmark)


def geometry_of(model: Model) -> tuple[float, float]:
    """(trail in m, head angle in degrees) of a model: c and 90 deg - lam (Meijaard 2007)."""
    p = model.benchmark
    return float(p.c), 90.0 - math.degrees(p.lam)
