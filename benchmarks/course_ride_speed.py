"""Cost of riding a whole course on the 3D plant: the road rig's compiled step against the
same rig's loads applied one by one, both measured in this run.

    python benchmarks/course_ride_speed.py [COURSE] [--seconds S] [--whole] [--clock wall|cpu]

COURSE defaults to the Edge 810 ride of ``../shared/rides`` (or of
``$WORKBENCH_SHARED_RIDES``; 41.4 km, 542 m of climbing,
bends down to 20 m radius), ridden as ``workbench timetrial COURSE --power 200 --cda 0.32
--crr 0.004 --mass 80 --model dart`` rides it (``time_trial``: the benchmark bicycle on
tyres on the course's road, the turn follower, corner braking at 0.6 g, gears, from 8 m/s).
Rides its first ``--seconds`` of ride time (the run's time cap) with the compiled step
(``workbench.control.rig_step``) and then load by load, and prints microseconds per 5 ms
step, the real-time factor and the whole ride's cost extrapolated from each (at the 4887 s
the 3D plant takes over it); ``--whole`` then rides the whole course with the compiled step
and prints its time and cost. A first, untimed ride of the same part compiles the kernels
and designs the follower's nodes it meets (kept for the process), so that the two timed
rides cost the same building; the whole ride designs the rest of its nodes as it meets
them, as a ride from the command line does (or loads them from the follower's design cache
on disk, ``workbench.control.design_store``: ``WORKBENCH_CACHE_DIR=off`` to design them all).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from workbench.course.course_files import read_course
from workbench.experiments.road_rides import ride_course, road_scenario
from workbench.scenario.library import CORNERING_LIMIT_G, COURSE_DT
from workbench.scenario.simulation import Simulation

SHARED_RIDES = Path(os.environ.get("WORKBENCH_SHARED_RIDES",
                                   Path(__file__).resolve().parents[2] / "shared" / "rides"))
"""``../shared/rides`` beside the repository, or the folder ``WORKBENCH_SHARED_RIDES`` names
(from a git worktree)."""
EDGE810 = SHARED_RIDES / "fitparse_Edge810-Vector-2013-08-16-15-35-10.fit"
RIDE_S = 4887.0
"""The 3D plant's time over the Edge 810 ride at these settings (docs/road_plant.md)."""
SETTINGS = {"power": 200.0, "mass": 80.0, "cda": 0.32, "crr": 0.004, "rho": 1.226, "speed": 8.0}
CLOCKS = {"wall": time.perf_counter, "cpu": time.process_time}


def ride_part(course, seconds: float, fused: bool, clock: Callable[[], float]
              ) -> tuple[float, int, bool]:
    """(time spent, steps, whether the compiled step rode) riding ``seconds`` of the course
    as ``ride_course`` does (its scenario, capped at ``seconds``)."""
    start = clock()
    scenario = road_scenario("benchmark", course=course, wind=None, dt=COURSE_DT,
                             cornering_limit_g=CORNERING_LIMIT_G, duration=seconds,
                             finish_m=float(course.distance[-1]) - 0.5, sample_interval=0.1,
                             **SETTINGS)
    simulation = Simulation(scenario, fused_step=fused)
    simulation.finish()
    return clock() - start, simulation.steps_done, simulation.fused is not None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("course", nargs="?", default=str(EDGE810))
    parser.add_argument("--seconds", type=float, default=120.0, help="ride time per run")
    parser.add_argument("--whole", action="store_true", help="then ride the whole course")
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="cpu",
                        help="this process's CPU time (default) or the wall clock")
    args = parser.parse_args()
    if not Path(args.course).is_file():
        raise SystemExit(f"no course file {args.course} (the Edge 810 ride is in "
                         "../shared/rides)")
    clock = CLOCKS[args.clock]
    course = read_course(Path(args.course))
    print(f"{course.name}: {course.length / 1000:.1f} km; first {args.seconds:g} s of ride")
    spent, steps, _ = ride_part(course, args.seconds, True, clock)
    print(f"  first ride (compiling, designing the follower's nodes met): {spent:.1f} s")
    for fused in (True, False):
        spent, steps, rode = ride_part(course, args.seconds, fused, clock)
        us = spent / steps * 1e6
        name = "compiled step" if rode else "load by load"
        print(f"  {name:14s} {us:7.1f} us/step  {COURSE_DT / (us * 1e-6):6.1f}x real time  "
              f"whole ride ~{RIDE_S / COURSE_DT * us * 1e-6 / 60:5.1f} min")
    if args.whole:
        start = clock()
        run = ride_course("benchmark", course, progress=sys.stderr.isatty(), **SETTINGS)
        spent = clock() - start
        print(f"whole ride, compiled step: {run.status}, {run.time_s:.1f} s over "
              f"{run.distance_m / 1000:.2f} km in {spent:.0f} s ({spent / 60:.1f} min)")


if __name__ == "__main__":
    main()
