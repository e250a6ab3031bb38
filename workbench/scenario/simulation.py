"""The one run loop: a steppable ``Simulation`` of a ``Scenario``, and ``run`` (a
``Simulation`` stepped to its end).

This is the only place the plant is stepped with its loads and sampled: every command and the
browser's scenarios go through it. A ``Simulation`` builds the rig (``workbench.scenario.build``),
steps it (``step(n)``), records a row of the one column vocabulary (``sample()``,
``workbench.scenario.columns``) and says how it stands (``status``: ``running`` until it ends
``finished``, ``fallen``, ``stalled``, ``blown_up`` or ``time_limit``); ``result()`` is the
``Run``. ``simulate(model, speed=, duration=, ...)`` is the ``Scenario`` of a released
bicycle from keywords, run, for scripts and tests that need no scenario file.

A run ends at its duration (``finished``), at its finish distance (``finished``, with the
finish time interpolated back over the overshoot), at its time cap before the finish
(``time_limit``), when the bicycle falls or the simulation blows up (the plant's status), or,
for a run with a rider, when it stalls (upright below
``workbench.core.run_status.STALL_SPEED_MPS``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np
import pandas as pd
from tqdm import tqdm

from ..control.rig_step import FusedRigStep
from ..core.run_status import (
    is_stalled,
    plant_status,
    stall_reason,
    steepest_pitch,
    time_limit_reason,
)
from ..loads.energy_meter import EnergyAccount, EnergyMeter
from ..model.files import Model
from ..plant.road_surface import FlatRoad, RoadSurface
from .build import PlantFactory, Rig, build
from .columns import ordered, rig_row
from .parts import CONTACTS, STEPPERS, Disturbances, InitialState, ModelChoice, Push, kind_name
from .result import Run
from .scenario import Scenario

PROGRESS_STEPS = 20000
"""Runs of more steps than this show a tqdm progress bar when ``progress`` is set."""


class Simulation:
    """A scenario's plant and loads, stepped on demand (see the module docstring).

    ``plant_factory`` replaces ``workbench.plant.build_plant`` (same signature), e.g. by a
    stand-in plant in the GUI's tests. A road rig whose loads the compiled step knows
    (``workbench.control.rig_step``: tyres, drag, power, gears, the turn follower or the
    upright balance or a step steer, and the meter) is stepped by it, one compiled call a
    step (``fused``), unless ``fused_step`` is False; any other rig, and this one once its
    loads change or while a push acts, load by load (``plant.step``)."""

    def __init__(self, scenario: Scenario, *, plant_factory: PlantFactory | None = None,
                 progress: bool = False, fused_step: bool = True) -> None:
        self.scenario = scenario
        self.rig: Rig = build(scenario, plant_factory=plant_factory)
        self.plant = self.rig.plant
        self.total_steps = int(round(scenario.time_limit / self.plant.dt))
        self.steps_done = 0
        self.distance = 0.0
        self.finish_time = math.nan
        self.ended = ""
        self.reason = ""
        self.rows: list[dict[str, Any]] = []
        self._previous = np.asarray(self.plant.position, dtype=float)[:2].copy()
        self._shifts = self._shift_count()
        self.energy = EnergyAccount()
        self.meter: EnergyMeter | None = None
        rig = self.rig
        if rig.tyres is not None and rig.aero is not None and rig.power is not None:
            self.meter = EnergyMeter(rig)
            self.energy = self.meter.energy
            self.plant.add_load(self.meter)
            self._energy0 = (self.plant.kinetic_energy(), self.plant.potential_energy())
        self.fused: FusedRigStep | None = None
        """The compiled step of the rig's loads, where it covers them."""
        if fused_step and self.meter is not None:
            self.fused = FusedRigStep.for_loads(
                self.plant, tyres=rig.tyres, aero=rig.aero, power=rig.power, gears=rig.gears,
                follower=rig.follower, braking=next(iter(rig.extra), None), meter=self.meter,
                steering=rig.steering)
        finish = scenario.finish_m
        self.bar = tqdm(total=round(finish if finish is not None else scenario.time_limit),
                        unit="m" if finish is not None else "s", leave=False,
                        disable=not progress or self.total_steps <= PROGRESS_STEPS)
        self._shown = 0

    # -- state -----------------------------------------------------------------------------
    @property
    def status(self) -> str:
        """``running``, or how the run ended (``workbench.core.run_status.STATUSES``)."""
        return self.ended or "running"

    @property
    def running(self) -> bool:
        """True until the run has ended."""
        return not self.ended

    @property
    def time(self) -> float:
        """The plant's time (s)."""
        return float(self.plant.time)

    def _shift_count(self) -> int:
        pedalling = self.rig.pedalling
        return len(pedalling.shifter.events) if pedalling is not None else 0

    # -- stepping --------------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """Advance ``n`` steps (fewer at the run's end), then check whether it ended."""
        if self.ended:
            return
        n = max(1, min(int(n), self.total_steps - self.steps_done))
        plant = self.plant
        fused = self.fused
        if fused is not None and fused.applies(n):
            fused.step(n)
        else:
            plant.step(n)
        self.steps_done += n
        position = np.asarray(plant.position, dtype=float)[:2]
        last = getattr(self.rig.follower, "last", None)
        self.distance = float(last.distance) if last is not None else \
            self.distance + float(np.hypot(*(position - self._previous)))
        self._previous = position.copy()
        self._check()

    def _check(self) -> None:
        plant, scenario = self.plant, self.scenario
        if plant.status != "running":
            self.ended, self.reason = plant_status(plant.status), plant.status_reason
        elif scenario.has_rider and is_stalled(plant.speed, plant.roll):
            self.ended, self.reason = "stalled", self._stall_text()
        elif scenario.finish_m is not None and self.distance >= scenario.finish_m:
            overshoot = (self.distance - scenario.finish_m) / max(plant.speed, 0.1)
            self.finish_time = plant.time - overshoot
            self.ended, self.reason = "finished", f"reached {scenario.finish_m:.0f} m"
        elif self.steps_done >= self.total_steps:
            if scenario.finish_m is not None:
                self.ended = "time_limit"
                self.reason = time_limit_reason(limit_s=plant.time, distance_m=self.distance,
                                                length_m=scenario.finish_m)
            else:
                self.ended = "finished"
                self.reason = f"rode {plant.time:.1f} s" if scenario.has_rider else ""

    def _stall_text(self) -> str:
        """Where the run stalled: the km and the gradient of its course (flat without one)."""
        course, d, t = self.rig.course, self.distance, self.plant.time
        if course is None:
            return stall_reason(distance_m=d, time_s=t, gradient=0.0, pitch=0.0)
        return stall_reason(distance_m=d, time_s=t, gradient=float(course.at(d).gradient),
                            pitch=steepest_pitch(d, course.distance, course.gradient))

    def sample(self) -> dict[str, Any]:
        """Record and return one row of the vocabulary for the current state."""
        row = rig_row(self.rig, self.distance)
        if self.rig.pedalling is not None:
            shifts = self._shift_count()
            row["shift"] = shifts > self._shifts
            self._shifts = shifts
        self.rows.append(row)
        return row

    def advance(self) -> None:
        """One sample interval: step, sample, show the progress."""
        interval = self.scenario.sample_interval
        every = 1 if interval is None else max(1, int(round(interval / self.plant.dt)))
        self.step(every)
        self.sample()
        value = self.distance if self.scenario.finish_m is not None else self.plant.time
        if round(value) > self._shown:
            self.bar.update(round(value) - self._shown)
            self._shown = round(value)

    def finish(self) -> Run:
        """Sample, step to the end sampling every interval, and return the ``Run``."""
        if not self.rows:
            self.sample()
        while self.running:
            self.advance()
        return self.result()

    def result(self) -> Run:
        """The ``Run`` so far (the energy account closed at the current state)."""
        self.bar.close()
        plant, rig = self.plant, self.rig
        if self.meter is not None:
            kinetic0, potential0 = self._energy0
            self.energy.delta_kinetic = plant.kinetic_energy() - kinetic0
            self.energy.delta_potential = plant.potential_energy() - potential0
        frame = pd.DataFrame(self.rows)
        frame = frame[ordered(frame.columns)]
        metadata = {"model": rig.model.name, "stepper": kind_name(self.scenario.stepper),
                    "contact": kind_name(self.scenario.contact), "dt": plant.dt,
                    "total_mass": plant.total_mass}
        return Run(frame=frame, status=self.status if self.ended else "running",
                   reason=self.reason, scenario=self.scenario, energy=self.energy,
                   time_s=self.finish_time, distance_m=self.distance, metadata=metadata)


def run(scenario: Scenario, *, progress: bool = False,
        plant_factory: PlantFactory | None = None) -> Run:
    """Run ``scenario`` to its end (the module docstring says when that is) and return the
    ``Run``: a row at the start, one every ``sample_interval`` and one at the end."""
    return Simulation(scenario, plant_factory=plant_factory, progress=progress).finish()


def simulate(model: Model | str, *, speed: float, duration: float, roll: float = 0.0,
             steer: float = 0.0, roll_rate: float = 0.0, steer_rate: float = 0.0,
             dt: float = 0.001, stepper: str = "fast", contact: str = "rolling",
             road: RoadSurface | None = None, pushes: Iterable[Push] = (),
             steer_torque: float = 0.0, crank_torque: float = 0.0,
             sample_interval: float | None = None, progress: bool = False,
             heading: float | None = None) -> Run:
    """Run the plant for ``duration`` s from an initial state (rad, rad/s, m/s) with
    ``pushes`` and whole-run ``steer_torque`` and ``crank_torque`` (N m); ``contact="tyre"``
    puts it on the model's ``[tyres]``. The ``Scenario`` of these keywords, run."""
    choice = ModelChoice(name=model) if isinstance(model, str) else \
        ModelChoice(name=model.name, loaded=model)
    scenario = Scenario(
        model=choice,
        initial=InitialState(speed=speed, roll=roll, steer=steer, roll_rate=roll_rate,
                             steer_rate=steer_rate, heading=heading),
        road=road if road is not None else FlatRoad(),
        disturbances=Disturbances(pushes=tuple(pushes), steer_torque=steer_torque,
                                  crank_torque=crank_torque),
        contact=CONTACTS[contact](), stepper=STEPPERS[stepper](), dt=dt, duration=duration,
        sample_interval=sample_interval)
    return run(scenario, progress=progress)
