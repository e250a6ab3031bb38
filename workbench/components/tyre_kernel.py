"""The tyre model of ``workbench.components.tyre`` compiled (numba), for the per-step loads.

``tyre_forces_into`` is ``tyre.tyre_forces`` operation for operation (paper §6.2, eqs. 4-5:
the same equations, in the same order, on floats): the parameters come as one array
(``parameter_array``, in ``PARAMETERS`` order, ``saturating`` as 0 or 1), the lag states as
two floats returned advanced, and the ``TyreForces`` fields are written to an array in
``FORCE_FIELDS`` order. Python's ``max(a, b)`` (``b`` only when it is larger) is spelled out
so that the results are the Python model's to the bit where the operations are IEEE ones;
the math functions (atan2, exp, sin, atan) are the C library's in both. Only the Magic
Formula option's friction circle differs: CPython's ``math.hypot`` has its own correctly
rounded algorithm, numba calls the C library's (they differ in the last bit at most).
"""

from __future__ import annotations

import math
from dataclasses import fields

import numpy as np
from numpy.typing import NDArray

from ..core.kernel_cache import njit
from .tyre import TyreForces, TyreParameters

PARAMETERS = tuple(f.name for f in fields(TyreParameters))
"""The order of ``parameter_array``."""
FORCE_FIELDS = tuple(f.name for f in fields(TyreForces))
"""The order of the force array ``tyre_forces_into`` writes (``TyreForces``' fields)."""
(CORNERING, CAMBER, ALIGNING, TWISTING, RELAXATION, VERTICAL_STIFFNESS, VERTICAL_DAMPING,
 ROLLING, LONGITUDINAL, FRICTION, SHAPE, CROWN, SATURATING) = range(len(PARAMETERS))


def parameter_array(p: TyreParameters) -> NDArray[np.float64]:
    """The parameters of one tyre as floats in ``PARAMETERS`` order."""
    return np.array([float(getattr(p, name)) for name in PARAMETERS])


def forces_record(values: list[float]) -> TyreForces:
    """A ``TyreForces`` from the values ``tyre_forces_into`` wrote (``FORCE_FIELDS`` order)."""
    return TyreForces(*values)


@njit(cache=True)
def _larger(a: float, b: float) -> float:
    """Python's ``max(a, b)``: ``b`` only if it is larger than ``a``."""
    return b if b > a else a


@njit(cache=True)
def _magic_formula(linear_force: float, limit: float, shape_factor: float) -> float:
    """``tyre.magic_formula``: F = D sin(C atan(F_lin / (C D))), zero for D <= 0 (Pacejka
    2012, eq. 4.49)."""
    if limit <= 0.0:
        return 0.0
    c = shape_factor
    return limit * math.sin(c * math.atan(linear_force / (c * limit)))


@njit(cache=True)
def tyre_forces_into(p: NDArray[np.float64], slip_force: float, slip_moment: float,
                     v_forward: float, v_lateral: float, slip_velocity_forward: float,
                     camber: float, penetration: float, penetration_rate: float,
                     wheel_radius: float, spin_sign: float, dt: float, speed_floor: float,
                     slip_mass: float, spin_torque: float, static_load: float,
                     out: NDArray[np.float64]) -> tuple[float, float]:
    """``tyre.tyre_forces`` (its docstring has the equations, paper §6.2 eqs. 4-5): the lag
    states (slip force, slip aligning moment) advanced by ``dt`` are returned, the forces
    written to ``out`` (``FORCE_FIELDS`` order). ``static_load`` NaN stands for None (the
    lateral stiffnesses at the vertical load)."""
    if penetration <= 0.0:
        fz = 0.0
    else:
        fz = _larger(0.0, p[VERTICAL_STIFFNESS] * penetration
                     + p[VERTICAL_DAMPING] * penetration_rate)
    speed = _larger(abs(v_forward), speed_floor)
    alpha = math.atan2(-v_lateral, _larger(abs(v_forward), speed_floor))
    relaxation_length = p[RELAXATION]
    if relaxation_length <= 0.0:
        lag = 1.0
    else:
        lag = 1.0 - math.exp(-abs(speed) * dt / relaxation_length)
    lateral_load = fz if static_load != static_load or fz <= 0.0 else static_load
    steady_slip_force = p[CORNERING] * lateral_load * alpha
    steady_slip_moment = -p[ALIGNING] * lateral_load * alpha
    slip_force += lag * (steady_slip_force - slip_force)
    slip_moment += lag * (steady_slip_moment - slip_moment)
    camber_force = -p[CAMBER] * lateral_load * camber
    twisting_moment = -p[TWISTING] * lateral_load * camber
    kappa = -slip_velocity_forward / speed
    slip_damping = p[LONGITUDINAL] * fz / speed
    offset_forward = p[ROLLING] * wheel_radius * spin_sign
    spin_change = dt * (fz * offset_forward - spin_torque) / (wheel_radius * slip_mass)
    longitudinal = (-slip_damping * (slip_velocity_forward + spin_change)
                    / (1.0 + slip_damping * dt / slip_mass))
    lagged_force = slip_force
    lateral = lagged_force + camber_force
    if p[SATURATING] != 0.0:
        limit = p[FRICTION] * fz
        saturated_lateral = _magic_formula(lateral, limit, p[SHAPE])
        scale = saturated_lateral / lateral if lateral != 0.0 else 1.0
        lagged_force *= scale
        camber_force *= scale
        lateral = saturated_lateral
        longitudinal = _magic_formula(longitudinal, limit, p[SHAPE])
        resultant = math.hypot(lateral, longitudinal)
        if resultant > limit > 0.0:
            shrink = limit / resultant
            lateral, lagged_force, camber_force = (lateral * shrink, lagged_force * shrink,
                                                   camber_force * shrink)
            longitudinal *= shrink
    offset_lateral = -p[CROWN] * math.sin(camber)
    out[0] = fz
    out[1] = longitudinal
    out[2] = lateral
    out[3] = lagged_force
    out[4] = camber_force
    out[5] = slip_moment + twisting_moment
    out[6] = slip_moment
    out[7] = fz * offset_lateral
    out[8] = -fz * p[ROLLING] * wheel_radius * spin_sign
    out[9] = offset_forward
    out[10] = offset_lateral
    out[11] = alpha
    out[12] = camber
    out[13] = kappa
    return slip_force, slip_moment
