"""Pacing Atkinson et al.'s (2007) windy 40 km at 10 m (issue 16: under 10 s): the two-level
solve of ``pacing.optimal_plan`` against the single fine-grid solve it replaced.

Run ``python benchmarks/pace_speed.py``. The course: 40 km flat, 5 km legs east then west
in turn, 4.4 m/s of wind from the east (head wind then tail wind, reversing in one 5 m
sample); the rider of ``tests/experiments/test_atkinson.py`` (80 kg, CdA 0.25 m^2, Crr
0.0032), CP 289 W, W' 20 kJ, Pmax 1.5 CP. Printed, each best of ``RUNS``, in one run so
that the machine's load is shared: the whole of ``pace`` (best constant power, plan,
forward re-simulation) with the default two-level solve and with ``coarse_factor=1`` (the
baseline: one IPOPT solve on the 10 m grid from the constant-power ride, as before), the
solve's own seconds and IPOPT's iterations, the finish times and savings of both (they
are different local optima of the same problem to within a few 1e-6 of the time), and the
1-minute load average before the runs. A second baseline, one constant-power point-mass
ride of the course, gives the cost in rides whatever the load.
"""

from __future__ import annotations

import os
import time


from workbench.course.builders import out_and_back_course
from workbench.course.course import Course
from workbench.experiments.pacing_study import RTOL, PacingResult, default_limit, pace
from workbench.reduced.martin_pointmass import RiderBike, SteadyWind, simulate
from workbench.reduced.wprime import CriticalPower

TARGET_S = 10.0
RUNS = 3
RIDER = RiderBike(mass=80.0, cda=0.25, crr=0.0032)
PHYSIOLOGY = CriticalPower(289.0, 20000.0)
WIND = SteadyWind(4.4, 90.0)


def windy_course() -> Course:
    """40 km flat out and back: 5 km legs heading east then west in turn (5 m samples)."""
    return out_and_back_course(40000.0, 5000.0, 5.0, name="Atkinson windy 40 km")


def best_pace(course: Course, coarse_factor: int) -> tuple[float, PacingResult]:
    runs = []
    for _ in range(RUNS):
        start = time.perf_counter()
        result = pace(course, RIDER, PHYSIOLOGY, limit=default_limit(PHYSIOLOGY), wind=WIND,
                      coarse_factor=coarse_factor)
        runs.append((time.perf_counter() - start, result))
    return min(runs, key=lambda run: run[0])


def line(label: str, wall: float, result: PacingResult) -> str:
    return (f"{label:<28} whole {wall:6.2f} s, solve {result.plan.solve_seconds:6.2f} s, "
            f"{result.plan.iterations:3d} iterations; plan {result.time_s:.3f} s, saving "
            f"{result.saving_s:.3f} s ({result.saving_percent:.3f} %), re-simulated "
            f"{result.resimulated_time_s:.3f} s, overlap {result.plan.overlap_w:.2f} W")


def main() -> None:
    course = windy_course()
    load = os.getloadavg()[0]
    two_level_wall, two_level = best_pace(course, coarse_factor=4)
    single_wall, single = best_pace(course, coarse_factor=1)
    start = time.perf_counter()
    simulate(course, RIDER, two_level.constant_power_w, wind=WIND, rtol=RTOL)
    ride = time.perf_counter() - start
    print(f"course: {course.name}, {two_level.plan.distance.size} nodes at 10 m; "
          f"1-min load average {load:.1f} on {os.cpu_count()} cores; best of {RUNS}")
    print(f"best constant power {two_level.constant_power_w:.1f} W, "
          f"{two_level.constant_power_time_s:.3f} s")
    print(line("two-level (40 m, then 10 m)", two_level_wall, two_level))
    print(line("baseline: one 10 m solve", single_wall, single))
    print(f"two-level / baseline: {two_level_wall / single_wall:.2f} (whole), "
          f"{two_level.plan.solve_seconds / single.plan.solve_seconds:.2f} (solve); "
          f"{two_level_wall / ride:.0f} and {single_wall / ride:.0f} constant-power rides "
          f"({1000 * ride:.0f} ms each); two-level "
          f"{'meets' if two_level_wall < TARGET_S else 'MISSES'} the {TARGET_S:.0f} s target")


if __name__ == "__main__":
    main()
