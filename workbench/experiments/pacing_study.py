"""An optimal pacing plan against the best constant power, and the plan ridden again.

``pace(course, rider, physiology, ...)`` is the library behind ``workbench pace``:

1. the best constant power the rider's W' allows: the power P > CP whose ride (the
   point-mass model, ``pointmass.simulate``) empties W' exactly at the finish. Skiba's
   balance at constant P > CP falls linearly, W'(T) = W'0 - (P - CP) T(P), so P solves
   P = CP + W'0 / T(P), found by iterating that map (a contraction: its slope
   (P - CP) |dT/dP| / T is at most (P - CP) / P, as time falls no faster than 1/P, and a
   third of that on the flat, so 4-6 rides reach 1e-3 W); capped at Pmax when W' outlasts the course even there (the constant
   Pmax: a top-gear fall-off of ``PowerLimit`` binds the plan, not this reference);
2. the minimum-time plan (``workbench.experiments.pacing.optimal_plan``) started from that ride;
3. the plan re-simulated forward by the point-mass model as a power-against-distance
   profile (``pointmass.PowerProfile``), and optionally ridden by the 3D plant with the path
   follower (``timetrial.time_trial(model="dart")``).

Every input is data and every result a new object: a sweep can call ``pace`` from many
processes at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..core.errors import ModelError
from ..course.course import Course
from ..reduced.martin_pointmass import (
    MIN_DRIVE_SPEED,
    PointMassResult,
    PowerProfile,
    RiderBike,
    SteadyWind,
    simulate,
)
from ..reduced.power_metrics import mean_power, normalized_power
from ..reduced.wprime import CriticalPower, wprime_balance
from .pacing import COARSE_FACTOR, DEFAULT_RESOLUTION_M, PacingPlan, PowerLimit, optimal_plan
from .time_trial import TimeTrialResult, time_trial

DEFAULT_PMAX_FACTOR = 1.5
"""Pmax as a multiple of CP when none is given: an assumption (time-trial efforts on short
climbs), not a measured limit; the savings depend on it (docs/pacing.md)."""
RTOL = 1e-6
"""Relative tolerance of the point-mass rides here. At the default 1e-4 a constant-power
ride's time jitters by 1e-4 from one power to the next on a hilly course (0.05 s on the
undulating course), the size of the differences wanted."""
CONSTANT_POWER_TOLERANCE_W = 1e-3


@dataclass(frozen=True, eq=False)
class PacingResult:
    """The plan, the constant-power ride it is measured against, and the plan ridden again."""

    course_name: str
    course_length_m: float
    physiology: CriticalPower
    limit: PowerLimit
    plan: PacingPlan
    constant_power_w: float
    constant: PointMassResult
    resimulated: PointMassResult
    dart: TimeTrialResult | None = None

    @property
    def time_s(self) -> float:
        """The plan's finish time (s), from the optimiser."""
        return self.plan.time_s

    @property
    def constant_power_time_s(self) -> float:
        """Finish time at the best constant power (s)."""
        return self.constant.time_s

    @property
    def saving_s(self) -> float:
        """Seconds the plan saves against the best constant power."""
        return self.constant_power_time_s - self.time_s

    @property
    def saving_percent(self) -> float:
        """The saving as a percentage of the constant-power time."""
        return 100.0 * self.saving_s / self.constant_power_time_s

    @property
    def mean_power_w(self) -> float:
        """The plan's time-weighted mean power (W)."""
        return mean_power(self.plan.time, self.plan.power)

    @property
    def normalized_power_w(self) -> float:
        """The plan's normalized power (W, Coggan)."""
        return normalized_power(self.plan.time, self.plan.power)

    @property
    def wprime_min_j(self) -> float:
        """Lowest W' balance of the plan (J)."""
        return float(np.min(self.plan.wprime))

    @property
    def skiba_wprime(self) -> np.ndarray:
        """W' balance (J) at the plan's nodes by Skiba's non-smooth model itself, integrated
        along the plan's own times and powers (``wprime.wprime_balance``)."""
        return wprime_balance(self.plan.time, self.plan.power, self.physiology)

    @property
    def resimulated_time_s(self) -> float:
        """The plan's power ridden forward by the point-mass model (s)."""
        return self.resimulated.time_s

    def frame(self) -> pd.DataFrame:
        """The plan against distance: distance_m, gradient, power_w, speed_mps, wprime_j,
        elapsed_s (``workbench pace --csv``)."""
        plan = self.plan
        return pd.DataFrame({"distance_m": plan.distance, "gradient": plan.gradient,
                             "power_w": plan.power, "speed_mps": plan.speed,
                             "wprime_j": plan.wprime, "elapsed_s": plan.time})

    def as_dict(self) -> dict:
        """The JSON of ``workbench pace`` (no NaN: a 3D ride that did not finish is null)."""
        out = {
            "course": self.course_name, "course_length_m": self.course_length_m,
            "cp_w": self.physiology.cp, "wprime_capacity_j": self.physiology.wprime,
            "pmax_w": self.limit.max_power, "top_gear_speed_mps": self.limit.top_gear_speed,
            "time_s": self.time_s, "constant_power_w": self.constant_power_w,
            "constant_power_time_s": self.constant_power_time_s,
            "saving_s": self.saving_s, "saving_percent": self.saving_percent,
            "mean_power_w": self.mean_power_w, "normalized_power_w": self.normalized_power_w,
            "wprime_min_j": self.wprime_min_j,
            "resimulated_time_s": self.resimulated_time_s,
            "resimulated_finished": self.resimulated.finished,
            "solver_iterations": self.plan.iterations,
            "solve_seconds": self.plan.solve_seconds,
        }
        if self.dart is not None:
            out["dart_time_s"] = self.dart.time_s if self.dart.finished else None
            out["dart_finished"] = self.dart.finished
            if self.dart.status:
                out["dart_status"] = self.dart.status
        out.update({"distance_m": self.plan.distance.tolist(),
                    "power_w": self.plan.power.tolist(),
                    "speed_mps": self.plan.speed.tolist(),
                    "wprime_j": self.plan.wprime.tolist(),
                    "elapsed_s": self.plan.time.tolist()})
        return out


def default_limit(physiology: CriticalPower) -> PowerLimit:
    """Pmax = DEFAULT_PMAX_FACTOR x CP, no top-gear fall-off."""
    return PowerLimit(DEFAULT_PMAX_FACTOR * physiology.cp)


def best_constant_power(course: Course, rider: RiderBike, physiology: CriticalPower,
                        limit: PowerLimit, *, wind: SteadyWind | None = None,
                        start_speed: float = 8.0) -> tuple[float, PointMassResult]:
    """The highest constant power (W) whose ride keeps Skiba's W' balance at or above zero
    to the finish, and that ride: the fixed point of P = CP + W'0 / T(P) (module
    docstring), at most ``limit.max_power``."""
    power = physiology.cp
    for _ in range(100):
        run = simulate(course, rider, power, start_speed=start_speed, wind=wind, rtol=RTOL)
        if not run.finished:
            raise ModelError(f"at {power:.0f} W the rider does not finish the course",
                             field="cp", value=physiology.cp)
        target = min(physiology.cp + physiology.wprime / run.time_s, limit.max_power)
        if abs(target - power) < CONSTANT_POWER_TOLERANCE_W:
            break
        power = target
    else:
        raise ModelError("the best constant power did not converge", field="cp",
                         value=physiology.cp)
    return target, simulate(course, rider, target, start_speed=start_speed, wind=wind,
                            rtol=RTOL)


def pace(course: Course, rider: RiderBike, physiology: CriticalPower, *,
         limit: PowerLimit | None = None, wind: SteadyWind | None = None, start_speed: float = 8.0,
         resolution_m: float = DEFAULT_RESOLUTION_M, model: str = "pointmass",
         bike_model: str = "benchmark", coarse_factor: int = COARSE_FACTOR) -> PacingResult:
    """The optimal plan over ``course`` against the best constant power (module docstring);
    ``model="dart"`` also rides the plan on the 3D plant (minutes, not seconds);
    ``coarse_factor`` as in ``optimal_plan`` (1: one solve on the fine grid)."""
    if model not in ("pointmass", "dart"):
        raise ModelError("must be pointmass or dart", field="--model", value=model)
    if not (math.isfinite(start_speed) and MIN_DRIVE_SPEED <= start_speed <= 30.0):
        raise ModelError(f"must be within {MIN_DRIVE_SPEED:g}..30 m/s", field="start_speed",
                         value=start_speed)
    wind = wind or SteadyWind()
    limit = limit or default_limit(physiology)
    if limit.max_power < physiology.cp:
        raise ModelError(f"must be at least the critical power ({physiology.cp:g} W)",
                         field="pmax", value=limit.max_power)
    power, constant = best_constant_power(course, rider, physiology, limit, wind=wind,
                                          start_speed=start_speed)
    plan = optimal_plan(course, rider, physiology, limit, constant, wind=wind,
                        start_speed=start_speed, resolution_m=resolution_m,
                        coarse_factor=coarse_factor)
    profile = PowerProfile(plan.distance, plan.power)
    resimulated = simulate(course, rider, profile, start_speed=start_speed, wind=wind,
                           rtol=RTOL)
    dart = (time_trial(course, rider, profile, wind=wind, start_speed=start_speed,
                       model="dart", bike_model=bike_model) if model == "dart" else None)
    return PacingResult(course.name, course.length, physiology, limit, plan, power, constant,
                        resimulated, dart)
