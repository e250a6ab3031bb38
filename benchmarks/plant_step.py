"""Microseconds per fast plant step, as a ratio to a bare DART ``World.step`` of the same
skeleton in the same run.

    python benchmarks/plant_step.py [--steps N] [--repeats K] [--clock wall|cpu]

For the benchmark bicycle and for road59 with its rider (every body of bicycle and rider,
the rider fused into the rear frame; and again with the jointed rider,
``build_plant(model, rider_joints=True)``: legs and arms on their own joints, feet on the
pedals and hands on the bar by constraint rows), rolling without slip at 5 m/s with
dt = 1 ms. The plant and the bare step are timed in alternation, ``--steps`` of each per
repeat (the plant restarted, untimed, before each), and each figure is the minimum over the
repeats (the least disturbed run). ``--clock cpu`` times with this thread's CPU time
(``time.thread_time``) instead of the wall clock: on a shared machine it leaves out the
moments the process waits for a core, which the wall clock counts. Targets: issue 3, the full bicycle and rider at 1 ms steps
20x faster than real time, 50 us a step or less; issue 12, the rolling plant's step within 5x
a bare ``World.step`` of the same skeleton, the jointed rider's within 10x.
"""

from __future__ import annotations

import argparse
import time
from typing import Callable

from workbench.plant import build_plant


CLOCKS = {"wall": time.perf_counter, "cpu": time.thread_time}


def interleaved(plant_steps: Callable[[int], None], bare_steps: Callable[[int], None],
                steps: int, repeats: int, prepare: Callable[[], None],
                clock: Callable[[], float] = time.perf_counter) -> tuple[float, float]:
    """(plant, bare) us per step: each repeat times ``steps`` plant steps (``prepare()``,
    untimed, before them) and then ``steps`` bare steps, so that a busy moment of the shared
    machine hits both alike; each figure is its minimum over the repeats."""
    best_plant = best_bare = float("inf")
    for _ in range(repeats):
        prepare()
        start = clock()
        plant_steps(steps)
        best_plant = min(best_plant, (clock() - start) / steps * 1e6)
        start = clock()
        bare_steps(steps)
        best_bare = min(best_bare, (clock() - start) / steps * 1e6)
    return best_plant, best_bare


def measure(model: str, steps: int, repeats: int, rider_joints: bool = False,
            clock: Callable[[], float] = time.perf_counter) -> tuple[float, float, int, int]:
    """(plant us/step, bare World.step us/step, body nodes, dofs) for one model."""
    plant = build_plant(model, stepper="fast", dt=0.001, rider_joints=rider_joints)
    bare = build_plant(model, stepper="fast", dt=0.001, rider_joints=rider_joints)
    bare.reset(speed=5.0, roll_rate=0.1)
    world = bare.world

    def restart() -> None:
        # The jointed rider with passive arms on the bar is not self-stable: it falls after
        # about 1.7 s from this start, so each repeat starts afresh (and --steps stays <= 1500).
        plant.reset(speed=5.0, roll_rate=0.1)
        if plant.status != "running":
            raise SystemExit(f"{model}: the plant stopped ({plant.status_reason})")

    def plant_steps(count: int) -> None:
        plant.step(count)
        if plant.status != "running":
            raise SystemExit(f"{model}: the plant stopped ({plant.status_reason}); use fewer "
                             "--steps")

    def bare_steps(count: int) -> None:
        for _ in range(count):
            world.step()

    plant_steps(10)  # the compiled kernels' first call (numba's cache load) is not timed
    plant_us, bare_us = interleaved(plant_steps, bare_steps, steps, repeats, restart, clock)
    return plant_us, bare_us, plant.skeleton.getNumBodyNodes(), plant.n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="wall",
                        help="wall clock (default) or this thread's CPU time")
    args = parser.parse_args()
    print(f"{'model':<14} {'nodes':>5} {'dofs':>4} {'plant us':>9} {'World.step us':>14} "
          f"{'ratio':>6} {'x real time':>11}")
    for model, rider_joints in (("benchmark", False), ("road59", False), ("road59", True)):
        plant_us, bare_us, nodes, dofs = measure(model, args.steps, args.repeats,
                                                 rider_joints, CLOCKS[args.clock])
        label = model + (" jointed" if rider_joints else "")
        print(f"{label:<14} {nodes:>5} {dofs:>4} {plant_us:9.1f} {bare_us:14.1f} "
              f"{plant_us / bare_us:6.2f} {1000.0 / plant_us:11.1f}")


if __name__ == "__main__":
    main()
