"""Optimal pacing of a 40 km course at 10 m resolution: wall time of ``pacing_study.pace``
(target under 10 s).

Run ``python benchmarks/pacing_speed.py``. The course is the synthetic 40 km rolling road of
``benchmarks/pointmass_speed.py`` (5 m samples); the rider 80 kg, CdA 0.30 m^2, Crr 0.004,
CP 300 W, W' 20 kJ, Pmax 450 W. Printed: the wall time of the whole (the best constant power
by its fixed-point rides, the collocation solve, the forward re-simulation), best of three,
with IPOPT's iterations and its solve's share; and, as the baseline measured in the same
run, one constant-power point-mass ride of the course, so the ratio says how many such rides
a plan costs whatever the machine's load.
"""

from __future__ import annotations

import time

import numpy as np

from workbench.course.course import Course
from workbench.experiments.pacing import PowerLimit
from workbench.experiments.pacing_study import RTOL, pace
from workbench.reduced.martin_pointmass import RiderBike, simulate
from workbench.reduced.wprime import CriticalPower

TARGET_S = 10.0
RESOLUTION_M = 10.0


def course_40km() -> Course:
    d = np.linspace(0.0, 40000.0, 8001)
    z = 25.0 * np.sin(d / 1800.0) + 6.0 * np.sin(d / 350.0)
    return Course.from_profile(d, z, name="rolling 40 km")


def main() -> None:
    course = course_40km()
    rider = RiderBike(mass=80.0, cda=0.30, crr=0.004)
    physiology = CriticalPower(300.0, 20000.0)
    limit = PowerLimit(450.0)
    runs = []
    for _ in range(3):
        start = time.perf_counter()
        result = pace(course, rider, physiology, limit=limit, resolution_m=RESOLUTION_M)
        runs.append((time.perf_counter() - start, result))
    total, result = min(runs, key=lambda run: run[0])
    start = time.perf_counter()
    simulate(course, rider, result.constant_power_w, rtol=RTOL)
    baseline = time.perf_counter() - start
    nodes = result.plan.distance.size
    print(f"course: {course.length / 1000:.0f} km, {nodes} nodes at {RESOLUTION_M:g} m "
          f"({4 * nodes} unknowns); plan {result.time_s:.1f} s vs constant "
          f"{result.constant_power_w:.1f} W {result.constant_power_time_s:.1f} s "
          f"(saving {result.saving_percent:.2f} %), re-simulated {result.resimulated_time_s:.1f} s")
    print(f"IPOPT: {result.plan.iterations} iterations, {result.plan.solve_seconds:.2f} s in "
          f"Opti.solve")
    print(f"pace, whole: {total:6.2f} s  "
          f"({'meets' if total < TARGET_S else 'MISSES'} the {TARGET_S:.0f} s target; "
          f"{total / baseline:.0f}x one constant-power point-mass ride of the course, "
          f"{1000 * baseline:.0f} ms)")


if __name__ == "__main__":
    main()
