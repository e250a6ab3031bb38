"""Cost of a road ride on tyres against a bare DART ``World.step`` of the same skeleton, both
measured in this run.

    python benchmarks/road_ride_speed.py [--seconds S] [--repeats K] [--loads] [--clock wall|cpu]

Steps the benchmark bicycle at 9 m/s four ways: a bare ``World.step`` of the tyre plant's
skeleton (no loads, no constraint solve: the floor of this design), the tyre plant with only
the tyre load, the road rig on a flat road at ``DT`` (tyres, drag, gears, power input, LQR
balance) and the rig with the turn follower on the 30 m bends course at ``COURSE_DT``,
starting 10 m before the first bend so that the run is in the bends (each rig runs the
``--seconds`` asked: the scenario's duration is set to it), and the browser's Free ride and
Step steer (road59 with its rider on tyres at 1 ms, balanced by the upright LQR; the step
steer's servo from 1 s) against a bare ``World.step`` of road59's tyre skeleton. Then road59's jointed rider
(``rider_joints=True``: legs and arms on their own joints, feet on the pedals by constraint
rows) pedalling 200 W through its legs (``JointedPedalling``) at 1 ms, rolling without slip,
against a bare ``World.step`` of its skeleton; it runs ``JOINTED_SECONDS`` (it is not
balanced: it falls after about 1.7 s). The flat-road and bends rigs are stepped by their
compiled step (``workbench.control.rig_step``: one compiled call a step for all the loads)
and, on the next line each, load by load (``Simulation(fused_step=False)``); ``--loads``
times the load-by-load path (the compiled step has no loads to time). Issue 12 asks 50x real time on the bends course and
10x real time for the jointed rider at 1 ms. ``--clock cpu`` times with this thread's CPU time
(``time.thread_time``) instead of the wall clock: on a shared machine it leaves out the
moments the process waits for a core. Building (LQR designs, the balance's gains
included, course, the follower's designs for the speeds and leans of the ride) is not
timed; each figure is the smallest of ``--repeats`` runs (the least disturbed, on a shared
machine).
Prints microseconds per step, each as a ratio to the bare step, and how much faster than real
time each runs; ``--loads`` adds where a bends step's time goes (each load's ``apply`` and
the plant's own step and status check, timed around the calls, and the part of the loads'
time spent in the plant's ``apply_body_wrench``, which ``apply_body_force`` calls, and
``apply_origin_wrench``, the tyre load's: both in the one "apply_body_wrench" line).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any, Callable

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from workbench.components.drag import Wind
from workbench.course.builders import bends_course
from workbench.experiments.road_rides import COURSE_DT, road_scenario
from workbench.loads.jointed_pedalling import JointedPedalling
from workbench.loads.tyres import TyreContactLoad
from workbench.model.files import load_model
from workbench.plant import build_plant
from workbench.scenario import library
from workbench.scenario.simulation import Simulation

DT = COURSE_DT
SPEED = 9.0
JOINTED_DT = 0.001
JOINTED_SECONDS = 1.0
BROWSER_DT = 0.001
BROWSER_RIDES = ("Free ride", "Step steer")


CLOCKS = {"wall": time.perf_counter, "cpu": time.thread_time}
clock: Callable[[], float] = time.perf_counter
"""The clock of ``best_of`` and ``load_breakdown`` (``--clock``)."""


def best_of(build: Callable[[], Callable[[], None]], repeats: int) -> float:
    """Smallest time (s, ``clock``) of calling what ``build()`` returns, ``repeats`` times;
    building is not timed."""
    times = []
    for _ in range(repeats):
        stepper = build()
        start = clock()
        stepper()
        times.append(clock() - start)
    return min(times)


def bare_world(steps: int, make_plant: Callable[[], Any]) -> Callable[[], Callable[[], None]]:
    """A builder of ``steps`` bare ``World.step`` calls on the skeleton of ``make_plant()``."""
    def build() -> Callable[[], None]:
        world = make_plant().world

        def go() -> None:
            for _ in range(steps):
                world.step()
        return go
    return build


def tyres_only(steps: int) -> Callable[[], None]:
    plant = build_plant("benchmark", contact="tyre", dt=DT)
    plant.reset(speed=SPEED)
    plant.add_load(TyreContactLoad(plant.model))
    return lambda: plant.step(steps)


def road_rig(model: str, seconds: float, fused: bool = True, **options) -> Simulation:
    """The one run loop's simulation of a road scenario of ``seconds`` (its ``rig`` holds the
    loads), stepped by the rig's compiled step where it applies unless ``fused`` is
    False."""
    return Simulation(road_scenario(model, duration=seconds, **options), fused_step=fused)


def run(simulation: Simulation, duration: float) -> None:
    simulation.step(round(duration / simulation.plant.dt))


def straight_rig(seconds: float, fused: bool = True) -> Callable[[], None]:
    rig = road_rig("benchmark", seconds, fused, power=200.0, dt=DT, speed=SPEED)
    if fused and rig.fused is None:
        raise SystemExit("the flat-road rig is not fused")
    # The balance's gains are designed on first use (51 Riccati solves, about 0.9 s):
    # before the clock starts, as the fused step's build does.
    rig.rig.balance.gain_table.sum()
    return lambda: run(rig, duration=seconds)


def bends_rig(seconds: float, fused: bool = True) -> Simulation:
    rig = road_rig("benchmark", seconds, fused, power=200.0, course=bends_course(straight=10.0),
                   dt=COURSE_DT, speed=SPEED)
    # 9 m/s in a 30 m bend is 0.28 g: design the nodes around it before the clock starts.
    rig.rig.follower.precompute(speed_range=(7.0, 11.0), max_lateral_acceleration=0.3)
    return rig


def course_rig(seconds: float, fused: bool = True) -> Callable[[], None]:
    rig = bends_rig(seconds, fused)
    return lambda: run(rig, duration=seconds)


def browser_ride(name: str, seconds: float, fused: bool = True) -> Callable[[], None]:
    """The browser's Free ride or Step steer as the GUI builds it (``scenario.library`` on
    road59 at ``BROWSER_DT``, 5 m/s, 150 W, 3 m/s of wind from 60 deg); the step steer's
    servo acts from 1 s to 1.1 s."""
    ride = library.step_steer if name == "Step steer" else library.free_ride
    scenario = ride(load_model("road59"), speed=5.0, power=150.0, cda=0.32,
                    wind=Wind.constant(3.0, 60.0), dt=BROWSER_DT, duration=seconds)
    simulation = Simulation(scenario, fused_step=fused)
    if fused and simulation.fused is None:
        raise SystemExit(f"the browser's {name} is not fused")
    simulation.rig.balance.gain_table.sum()  # designed before the clock starts
    return lambda: run(simulation, duration=seconds)


def road59_skeleton() -> Any:
    """road59's tyre plant at ``BROWSER_DT``, reset at 5 m/s."""
    plant = build_plant("road59", contact="tyre", dt=BROWSER_DT)
    plant.reset(speed=5.0, roll_rate=0.5)
    return plant


def jointed_rider(steps: int) -> Callable[[], None]:
    """road59's jointed rider pedalling 200 W at ``JOINTED_DT`` from 5 m/s."""
    plant = build_plant("road59", dt=JOINTED_DT, rider_joints=True)
    plant.reset(speed=5.0, roll_rate=0.1)
    plant.add_load(JointedPedalling(plant.model, 200.0))

    def go() -> None:
        plant.step(steps)
        if plant.status != "running":
            raise SystemExit(f"the jointed rider stopped ({plant.status_reason})")
    return go


def tyre_skeleton(dt: float) -> Any:
    """The tyre plant of the benchmark bicycle, reset at ``SPEED``."""
    plant = build_plant("benchmark", contact="tyre", dt=dt)
    plant.reset(speed=SPEED)
    return plant


def jointed_skeleton() -> Any:
    """road59 with its jointed rider, reset at 5 m/s."""
    plant = build_plant("road59", dt=JOINTED_DT, rider_joints=True)
    plant.reset(speed=5.0, roll_rate=0.1)
    return plant


def load_breakdown(seconds: float) -> Counter:
    """Mean microseconds a bends step spends in each load's ``apply`` and in the plant's
    own step (``plant.step`` less the loads)."""
    rig = bends_rig(seconds, fused=False)
    plant = rig.plant
    spent: Counter = Counter()

    class Timed:
        def __init__(self, load) -> None:
            self.load, self.name = load, type(load).__name__
            self.runs_last = getattr(load, "runs_last", False)

        def apply(self, plant) -> None:
            start = clock()
            self.load.apply(plant)
            spent[self.name] += clock() - start

    plant.loads = [Timed(load) for load in plant.loads]
    inside = Counter()

    def timed(method: Callable[..., None]) -> Callable[..., None]:
        def call(*args) -> None:
            start = clock()
            method(*args)
            inside["apply_body_wrench"] += clock() - start
        return call

    # The plant's own share of the loads' time: its apply_body_wrench (apply_body_force
    # calls it; drag's one) and apply_origin_wrench (the tyre load's, one a wheel); timed
    # around the calls, not subtracted. The one compiled call that adds them to tau before
    # the step is in the plant's own time.
    plant.apply_body_wrench = timed(plant.apply_body_wrench)
    plant.apply_origin_wrench = timed(plant.apply_origin_wrench)
    steps = round(seconds / COURSE_DT)
    start = clock()
    plant.step(steps)
    total = clock() - start
    spent["plant (step, contacts, status)"] = total - sum(spent.values())
    spent["  of the loads: apply_body_wrench"] = inside["apply_body_wrench"]
    return Counter({name: value / steps * 1e6 for name, value in spent.items()})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=4.0, help="simulated s per run")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--loads", action="store_true", help="time each load of a bends step")
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="wall",
                        help="wall clock (default) or this thread's CPU time")
    args = parser.parse_args()
    global clock
    clock = CLOCKS[args.clock]
    steps = round(args.seconds / DT)
    course_steps = round(args.seconds / COURSE_DT)
    bare = best_of(bare_world(steps, lambda: tyre_skeleton(DT)), args.repeats) / steps * 1e6
    bare_course = best_of(bare_world(course_steps, lambda: tyre_skeleton(COURSE_DT)),
                          args.repeats) / course_steps * 1e6
    tyres = best_of(lambda: tyres_only(steps), args.repeats) / steps * 1e6
    straight = best_of(lambda: straight_rig(args.seconds), args.repeats) / steps * 1e6
    straight_loads = best_of(lambda: straight_rig(args.seconds, fused=False),
                             args.repeats) / steps * 1e6
    course = best_of(lambda: course_rig(args.seconds), args.repeats) / course_steps * 1e6
    per_load = best_of(lambda: course_rig(args.seconds, fused=False),
                       args.repeats) / course_steps * 1e6
    browser_steps = round(args.seconds / BROWSER_DT)
    bare_browser = best_of(bare_world(browser_steps, road59_skeleton),
                           args.repeats) / browser_steps * 1e6
    browser: dict[tuple[str, bool], float] = {}
    for name in BROWSER_RIDES:
        for fused in (True, False):
            browser[name, fused] = best_of(
                lambda name=name, fused=fused: browser_ride(name, args.seconds, fused),
                args.repeats) / browser_steps * 1e6
    jointed_steps = round(JOINTED_SECONDS / JOINTED_DT)
    bare_rider = best_of(bare_world(jointed_steps, jointed_skeleton),
                         args.repeats) / jointed_steps * 1e6
    rider = best_of(lambda: jointed_rider(jointed_steps), args.repeats) / jointed_steps * 1e6

    def line(name: str, us: float, base: float, dt: float) -> str:
        return (f"{name:34s} {us:8.1f} us/step  {us / base:5.1f}x bare  "
                f"{dt / (us * 1e-6):6.1f}x real time at {dt * 1e3:g} ms")

    print(line("bare World.step, tyre skeleton", bare, bare, DT))
    print(line("tyre plant, tyre load only", tyres, bare, DT))
    print(line("road rig, flat road", straight, bare, DT))
    print(line("  the same, load by load", straight_loads, bare, DT))
    print(line("road rig, bends course", course, bare_course, COURSE_DT))
    print(line("  the same, load by load", per_load, bare_course, COURSE_DT))
    print(line("bare World.step, road59 tyre plant", bare_browser, bare_browser, BROWSER_DT))
    for name in BROWSER_RIDES:
        print(line(f"browser's {name}, road59", browser[name, True], bare_browser,
                   BROWSER_DT))
        print(line("  the same, load by load", browser[name, False], bare_browser,
                   BROWSER_DT))
    print(line("bare World.step, jointed rider", bare_rider, bare_rider, JOINTED_DT))
    print(line("jointed rider pedalling, rolling", rider, bare_rider, JOINTED_DT))
    if args.loads:
        print("a bends step, by load (us):")
        breakdown = load_breakdown(args.seconds)
        inside = breakdown.pop("  of the loads: apply_body_wrench")
        for name, us in breakdown.most_common():
            print(f"  {name:32s} {us:8.1f}")
        print(f"  {'(of the loads: apply_body_wrench)':32s} {inside:8.1f}")


if __name__ == "__main__":
    main()
