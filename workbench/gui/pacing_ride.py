"""Pacing on the time trial: the rider rides constant power (the Power slider) or the optimal
plan of ``workbench pace`` (``workbench.experiments.pacing_study.pace``: the minimum-time
power against distance under Skiba's W' balance, a CasADi/IPOPT collocation), and the page
shows the W' balance of the power actually ridden.

``PacedSimulation`` is the GUI simulation (``workbench.gui.simulation.Simulation``) with
that choice added; it computes no physics of its own:

- the plan is solved by the library on a planner thread (``Planner``), never on the
  simulation thread or viser's event loop; until it arrives the page says "planning..." and
  the rider keeps the power it had;
- the plan drives the crank power by course distance (``PlanPower`` over the library's
  ``PowerProfile``), carried across plant rebuilds (a geometry change mid-ride builds a new
  power input that counts its distance from zero);
- ``WPrimeMeter`` integrates Skiba's balance (``workbench.reduced.wprime.wprime_balance``,
  Skiba et al. 2015) over the mean power ridden in each step chunk (the crank work done in it
  over its duration), so braking for a bend, a stall or a slow cadence show as they are
  ridden, not as planned.

The plan is for the whole course from the start line: changed mid-ride (a new CP, W', CdA,
wind, mass or launch speed), the new plan takes over at the distance reached.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..core.errors import ModelError
from ..experiments.pacing_study import PacingResult, pace
from ..reduced.martin_pointmass import MIN_DRIVE_SPEED, PowerProfile, RiderBike, SteadyWind
from ..reduced.wprime import CriticalPower, wprime_balance
from .scenario_menu import TIME_TRIAL
from .simulation import Simulation
from .slider_limits import Limit, checked_number
from .snapshot import format_duration

CONSTANT_POWER = "Constant power"
OPTIMAL_PLAN = "Optimal plan"
PACING_CHOICES = (CONSTANT_POWER, OPTIMAL_PLAN)

PACING_LIMITS: dict[str, Limit] = {
    "cp": Limit(100.0, 500.0, 5.0, "W", "Critical power (W)"),
    "wprime_kj": Limit(0.0, 40.0, 1.0, "kJ", "W' (kJ)"),
}
"""Slider ranges of the rider's physiology (Skiba's CP and W'; 20 kJ is the library's
assumed default, ``workbench.reduced.wprime.DEFAULT_WPRIME_J``)."""

CRR = 0.004
RHO = 1.22
"""Rolling resistance and air density of the planned point-mass ride: the values of the page's
own point-mass prediction (``Simulation.predicted_finish``), so the two finishes compare."""


@dataclass(frozen=True)
class SetPacing:
    """A page event: set ``field`` (``pacing``, ``cp`` or ``wprime_kj``) to ``value``."""

    field: str
    value: Any


@dataclass(frozen=True)
class PacingSettings:
    """The pacing choice and the rider's physiology (CP in W, W' in kJ as the slider shows)."""

    pacing: str = CONSTANT_POWER
    cp: float = 250.0
    wprime_kj: float = 20.0

    def with_value(self, name: str, value: Any) -> PacingSettings:
        """A copy with ``name`` set; ModelError for an unknown field or a value outside its
        range (``workbench.gui.slider_limits.checked_number``, as the simulation's sliders)."""
        if name == "pacing":
            if value not in PACING_CHOICES:
                raise ModelError(f"must be one of {', '.join(PACING_CHOICES)}",
                                 field="pacing", value=value)
            return replace(self, pacing=str(value))
        if name not in PACING_LIMITS:
            raise ModelError("not a pacing setting", field=name, value=value)
        return replace(self, **{name: checked_number(name, value, PACING_LIMITS[name])})

    @property
    def physiology(self) -> CriticalPower:
        """Skiba's CP (W) and W' (J)."""
        return CriticalPower(cp=self.cp, wprime=1000.0 * self.wprime_kj)


class WPrimeMeter:
    """Skiba's W' balance (J) of the ridden power: ``add(duration, mean_power)`` per chunk,
    each integrated exactly at its constant mean power by ``wprime_balance``."""

    def __init__(self, physiology: CriticalPower) -> None:
        self.physiology = physiology
        self.balance = physiology.wprime
        self.lowest = physiology.wprime

    def reset(self, physiology: CriticalPower) -> None:
        """Full again, for ``physiology``."""
        self.physiology = physiology
        self.balance = self.lowest = physiology.wprime

    def add(self, duration: float, mean_power: float) -> None:
        """``duration`` s ridden at ``mean_power`` W."""
        if duration <= 0.0:
            return
        self.balance = float(wprime_balance([0.0, duration], [mean_power, mean_power],
                                            self.physiology, initial=self.balance)[-1])
        self.lowest = min(self.lowest, self.balance)


class PlanPower:
    """P(t, x) in W for the crank power input: the plan at course distance ``offset + x``
    (x is the power input's own distance, from zero when a rebuild made it)."""

    def __init__(self, plan: PowerProfile, offset: float) -> None:
        self.offset = offset
        self._power = plan.function()

    def __call__(self, time: float, distance: float) -> float:
        return self._power(time, self.offset + distance)


PlanKey = tuple[float, ...]


class Planner:
    """Solves plans on a thread of its own, one at a time, the latest request winning:
    ``request(key, solve)``, then ``take()`` on the simulation thread returns
    ``(key, result, error)`` once, when a solve ends."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._wanted: tuple[PlanKey, Callable[[], PacingResult]] | None = None
        self._done: tuple[PlanKey, PacingResult | None, str] | None = None
        self._thread: threading.Thread | None = None
        self.solving_key: PlanKey | None = None

    def request(self, key: PlanKey, solve: Callable[[], PacingResult]) -> None:
        """Solve ``solve()`` for ``key`` after the solve under way (if any)."""
        with self._lock:
            self._wanted = (key, solve)
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name="pacing-planner",
                                                daemon=True)
                self._thread.start()

    def _run(self) -> None:
        while True:
            with self._lock:
                if self._wanted is None:
                    self._thread = None
                    return
                (key, solve), self._wanted = self._wanted, None
                self.solving_key = key
            try:
                done: tuple[PlanKey, PacingResult | None, str] = (key, solve(), "")
            except ModelError as error:
                done = (key, None, str(error))
            with self._lock:
                self._done, self.solving_key = done, None

    def take(self) -> tuple[PlanKey, PacingResult | None, str] | None:
        """The last finished solve, once (None if none finished since the last call)."""
        with self._lock:
            done, self._done = self._done, None
        return done

    def busy(self) -> bool:
        """True while a solve runs or waits."""
        with self._lock:
            return self._thread is not None

    def join(self, timeout: float) -> None:
        """Wait up to ``timeout`` s for the solves under way (tests, shutdown)."""
        thread = self._thread
        if thread is not None:
            thread.join(timeout)


class PacedSimulation(Simulation):
    """The GUI simulation with the pacing choice (module docstring). Extra state read by the
    page: ``pacing``, ``plan`` (a ``PacingResult`` or None), ``plan_note`` and ``meter``."""

    def __init__(self, *args: Any, pacing: PacingSettings = PacingSettings(),
                 **kwargs: Any) -> None:
        self.pacing = pacing
        self.meter = WPrimeMeter(pacing.physiology)
        self.planner = Planner()
        self.plan: PacingResult | None = None
        self.plan_key: PlanKey | None = None
        self.plan_note = ""
        self._metered: Any = None
        self._work = 0.0
        super().__init__(*args, **kwargs)

    @property
    def paced(self) -> bool:
        """True on a time trial with a course and a rider."""
        return self.settings.scenario == TIME_TRIAL and self.course is not None and \
            self.rider is not None

    # -- the plan ---------------------------------------------------------------------------
    def plan_inputs(self) -> PlanKey:
        """What the plan depends on: CP, W', CdA, wind, launch speed and total mass."""
        s, p = self.settings, self.pacing
        return (p.cp, p.wprime_kj, s.cda, s.wind_speed, s.wind_from_deg, s.launch_speed,
                float(self.model.benchmark.total_mass))

    def _solve(self, key: PlanKey) -> PacingResult:
        cp, wprime_kj, cda, wind_speed, wind_from, launch, mass = key
        rider = RiderBike(mass=mass, cda=cda, crr=CRR, rho=RHO)
        return pace(self.course, rider, CriticalPower(cp, 1000.0 * wprime_kj),
                    wind=SteadyWind(wind_speed, wind_from),
                    start_speed=max(launch, MIN_DRIVE_SPEED))

    def _want_plan(self) -> None:
        """Order a plan for the current inputs unless it is there or being solved."""
        if self.pacing.pacing != OPTIMAL_PLAN or self.course is None or \
                self.settings.scenario != TIME_TRIAL:
            return
        key = self.plan_inputs()
        if key == self.plan_key or key == self.planner.solving_key:
            return
        self.plan_note = "planning..."
        self.planner.request(key, lambda: self._solve(key))

    def _take_plan(self) -> None:
        done = self.planner.take()
        if done is None:
            return
        key, result, error = done
        if key != self.plan_inputs():
            self._want_plan()  # the inputs moved on while it was solved
            return
        if result is None:
            self.plan_note = f"no plan: {error}"
            return
        self.plan, self.plan_key, self.plan_note = result, key, ""
        self._install_power()

    def _install_power(self) -> None:
        """The rider's power source: the plan, or the Power slider's constant power."""
        if not self.paced:
            return
        power = self.rider.power
        if self.pacing.pacing == OPTIMAL_PLAN and self.plan is not None:
            profile = PowerProfile(self.plan.plan.distance, self.plan.plan.power)
            power.power = PlanPower(profile, self.distance - power.distance)
        else:
            power.power = float(self.settings.power)

    # -- the run loop's hooks -------------------------------------------------------------
    def _build(self, model: Any, initial: Any = None) -> Any:
        plant = super()._build(model, initial)
        self._install_power()
        return plant

    def reset(self) -> None:
        super().reset()
        self.meter.reset(self.pacing.physiology)
        self._metered, self._work = None, 0.0
        self._want_plan()

    def apply(self, event: Any) -> None:
        """A pacing event here; every other event as ``Simulation.apply``, then the power
        source put back (a slider's ``RiderLoads.update`` sets constant power)."""
        if isinstance(event, SetPacing):
            physiology = self.pacing.physiology
            self.pacing = self.pacing.with_value(event.field, event.value)
            if self.pacing.physiology != physiology:
                self.meter.reset(self.pacing.physiology)
        else:
            super().apply(event)
        self._want_plan()
        self._install_power()

    def step(self, n: int = 1) -> None:
        """Take a finished plan, step, and meter W' over the chunk's mean ridden power."""
        self._take_plan()
        self.flush()  # a pending reset or rebuild first, so the chunk's clock is continuous
        start = self.time
        super().step(n)
        if not self.paced:
            return
        power = self.rider.power
        if power is not self._metered:
            self._metered, self._work = power, 0.0
        work, self._work = power.work - self._work, power.work
        duration = self.time - start
        if duration > 0.0:
            self.meter.add(duration, work / duration)

    # -- readouts ---------------------------------------------------------------------------
    def plan_wprime_at(self, distance: float) -> float:
        """The plan's W' balance (J) at ``distance`` (m), NaN without a plan."""
        if self.plan is None:
            return math.nan
        plan = self.plan.plan
        return float(np.interp(distance, plan.distance, plan.wprime))

    def _readouts(self) -> dict[str, str]:
        readouts = super()._readouts()
        if self.settings.scenario != TIME_TRIAL or self.course is None:
            return readouts
        pacing = self.pacing
        riding = "optimal plan" if pacing.pacing == OPTIMAL_PLAN and self.plan is not None \
            else "constant power"
        readouts["Pacing"] = riding + (f" ({self.plan_note})" if self.plan_note and
                                       pacing.pacing == OPTIMAL_PLAN else "")
        readouts["W' balance"] = (f"{self.meter.balance / 1000:.1f} of "
                                  f"{pacing.wprime_kj:.0f} kJ (CP {pacing.cp:.0f} W)")
        if pacing.pacing == OPTIMAL_PLAN and self.plan is not None:
            plan = self.plan
            readouts["Plan's predicted finish"] = format_duration(plan.resimulated_time_s)
            readouts["Best constant power, same W'"] = (
                f"{plan.constant_power_w:.0f} W: {format_duration(plan.constant_power_time_s)}")
        return readouts
