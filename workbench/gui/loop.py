"""The simulation thread: steps a simulation paced to wall-clock time and publishes snapshots.

The shape of MuJoCo's viewer and of viser's physics examples: one thread owns the simulation.
Each pass it applies the events the page posted (``workbench.gui.events``), steps while
simulated time lags ``speed_factor`` times the wall time since the last anchor (using at most
a bounded share of a frame, so publishing never starves), and every ``1 / publish_rate``
seconds hands a snapshot to ``publish`` (the scene and plots). When the simulation cannot keep
up, the clock is re-anchored instead of running ever further behind, and the achieved rate
says so.

Publishing waits for viser's event loop, which every tab's drawing shares: with four tabs on
a busy machine a 30 Hz frame could take longer than its period, the simulation thread spent
its time waiting, and the ride went in jerks (uneven simulated time per 0.1 s). So the
publishing period follows what a frame costs: at most ``PUBLISH_SHARE`` of the wall time is
spent publishing (period >= cost / share, from a moving average of the cost), between the
asked rate and ``MIN_PUBLISH_RATE``; the scene then updates at the rate the event loop keeps
up with and the simulation keeps stepping evenly in between.

A still simulation (paused, fallen, blown up, finished) publishes only when something changed
(an event was applied, simulated time moved) and otherwise once every
``IDLE_PUBLISH_PERIOD``, so it costs almost nothing and streams almost nothing.
"""

from __future__ import annotations

import math
import threading
import time
import traceback
from collections import deque
from dataclasses import dataclass
from typing import Any, Callable, Protocol

from ..core.errors import ModelError
from .events import Event, EventQueue, SetModel, SetPaused, SetSpeedFactor
from .model_switch import switch_model

MAX_LAG = 0.25
"""Wall seconds the simulation may fall behind before the clock is re-anchored."""

STEP_SHARE = 0.8
"""Share of each publishing period the loop may spend stepping before it publishes."""

MIN_SPEED_FACTOR, MAX_SPEED_FACTOR = 0.01, 10.0

PUBLISH_SHARE = 0.25
"""Largest share of wall time the loop thread spends publishing (waiting for the event loop)."""

MIN_PUBLISH_RATE = 5.0
"""Slowest publishing rate (Hz) the period may fall to when frames are costly."""

COST_SMOOTHING = 0.2
"""Weight of the newest frame's cost in the moving average that sets the period."""

IDLE_PUBLISH_PERIOD = 1.0
"""Wall seconds between publishes of a still simulation with nothing new to show."""


class Steppable(Protocol):
    """What the loop needs from a simulation (``workbench.gui.simulation.Simulation``)."""

    time: float
    dt: float

    @property
    def running(self) -> bool: ...

    def apply(self, event: Event) -> None: ...

    def step(self, n: int) -> None: ...

    def snapshot(self) -> Any: ...


@dataclass(frozen=True)
class LoopStats:
    """What the loop achieved over its last second: simulated seconds per wall second, frames
    published per wall second, the requested speed factor, and whether it is paused."""

    simulation_rate: float
    frame_rate: float
    speed_factor: float
    paused: bool


@dataclass(frozen=True)
class RunTotals:
    """What the loop achieved since it started: simulated seconds stepped (summed across
    resets), wall seconds it spent running (not paused, not fallen or finished), and the
    simulated seconds asked for in those (wall time times the speed factor then)."""

    simulated: float
    running_wall: float
    asked: float

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per running wall second (0 before it ran)."""
        return self.simulated / self.running_wall if self.running_wall > 0.0 else 0.0

    @property
    def share_of_asked(self) -> float:
        """Simulated seconds per simulated second asked for (1: it kept up; 0 before it ran)."""
        return self.simulated / self.asked if self.asked > 0.0 else 0.0


class SimulationLoop:
    """Runs ``simulation`` on its own thread (see the module docstring).

    ``publish(snapshot, stats)`` is called on the loop thread at ``publish_rate`` Hz;
    ``on_error(message)`` when an event is refused (a ``ModelError``) or stepping raised.
    """

    def __init__(self, simulation: Steppable, events: EventQueue, *,
                 publish: Callable[[Any, LoopStats], None],
                 on_error: Callable[[str], None] = lambda message: None,
                 publish_rate: float = 30.0, speed_factor: float = 1.0,
                 paused: bool = False) -> None:
        self.simulation = simulation
        self.events = events
        self.publish = publish
        self.on_error = on_error
        self.asked_period = 1.0 / publish_rate
        """The period asked for (1 / ``publish_rate``); ``period`` is the one in use."""
        self.period = self.asked_period
        self.publish_cost = 0.0
        """Moving average (s) of the wall time one publish took."""
        self.speed_factor = speed_factor
        self.paused = paused
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._frame_times: deque[float] = deque()
        self._sim_marks: deque[tuple[float, float]] = deque()
        self._anchor_wall = 0.0
        self._anchor_sim = 0.0
        self._changed = True
        self._last_publish = -math.inf
        self._published_time = math.nan
        self.frames_published = 0
        self._last_pass: float | None = None
        self._simulated = self._running_wall = self._asked = 0.0

    # -- thread control -------------------------------------------------------------------
    def start(self) -> None:
        """Start the loop thread (a daemon, so a crashed caller cannot keep the process up)."""
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="simulation-loop", daemon=True)
        self._thread.start()

    def stop(self, timeout: float = 5.0) -> None:
        """Ask the loop to finish and wait for it."""
        self._stop.set()
        self.events.post(SetPaused(self.paused))  # wake a waiting loop
        if self._thread is not None:
            self._thread.join(timeout)
            self._thread = None

    @property
    def alive(self) -> bool:
        """True while the loop thread runs."""
        return self._thread is not None and self._thread.is_alive()

    # -- one pass -------------------------------------------------------------------------
    def _reanchor(self, now: float) -> None:
        self._anchor_wall = now
        self._anchor_sim = self.simulation.time

    def apply_events(self, now: float) -> None:
        """Apply pending events; loop-level ones (pause, speed) here, the rest to the plant."""
        for event in self.events.drain():
            self._changed = True
            try:
                if isinstance(event, SetPaused):
                    self.paused = event.paused
                elif isinstance(event, SetSpeedFactor):
                    self.speed_factor = min(max(float(event.factor), MIN_SPEED_FACTOR),
                                            MAX_SPEED_FACTOR)
                elif isinstance(event, SetModel):
                    switch_model(self.simulation, event.model)
                else:
                    self.simulation.apply(event)
            except ModelError as error:
                self.on_error(str(error))
            except Exception as error:  # a bug must not kill the server: report it instead
                traceback.print_exc()
                self.on_error(f"{type(error).__name__}: {error}")
            self._reanchor(now)

    def advance(self, now: float, budget_end: float) -> None:
        """Step while simulated time lags the paced target, until ``budget_end``."""
        simulation = self.simulation
        wall = 0.0 if self._last_pass is None else now - self._last_pass
        self._last_pass = now
        if self.paused or not simulation.running:
            self._reanchor(now)
            return
        self._running_wall += wall
        self._asked += wall * self.speed_factor
        started = simulation.time
        target = self._anchor_sim + (now - self._anchor_wall) * self.speed_factor
        chunk = max(1, int(round(0.002 / simulation.dt)))
        while simulation.running and simulation.time + 0.5 * simulation.dt < target:
            remaining = int((target - simulation.time) / simulation.dt + 0.5)
            simulation.step(max(1, min(chunk, remaining)))
            if time.perf_counter() >= budget_end:
                break
        self._simulated += max(0.0, simulation.time - started)
        lag = (target - simulation.time) / self.speed_factor
        if lag > MAX_LAG:
            self._reanchor(time.perf_counter())

    def _record(self, now: float) -> None:
        self._frame_times.append(now)
        self._sim_marks.append((now, self.simulation.time))
        while self._frame_times and self._frame_times[0] < now - 1.0:
            self._frame_times.popleft()
        while len(self._sim_marks) > 1 and self._sim_marks[0][0] < now - 1.0:
            self._sim_marks.popleft()

    def stats(self) -> LoopStats:
        """Rates measured over the last second of publishing."""
        frames = self._frame_times
        frame_rate = (len(frames) - 1) / (frames[-1] - frames[0]) if len(frames) > 1 and \
            frames[-1] > frames[0] else 0.0
        marks = self._sim_marks
        simulation_rate = 0.0
        if len(marks) > 1 and marks[-1][0] > marks[0][0]:
            simulation_rate = max(0.0, (marks[-1][1] - marks[0][1])
                                  / (marks[-1][0] - marks[0][0]))
        return LoopStats(simulation_rate=simulation_rate, frame_rate=frame_rate,
                         speed_factor=self.speed_factor, paused=self.paused)

    def totals(self) -> RunTotals:
        """Simulated and running wall seconds since the loop started (see ``RunTotals``)."""
        return RunTotals(simulated=self._simulated, running_wall=self._running_wall,
                         asked=self._asked)

    def _follow_cost(self, cost: float) -> None:
        """Set the publishing period from the moving average of a publish's wall ``cost``:
        period = clamp(cost / PUBLISH_SHARE, asked period, 1 / MIN_PUBLISH_RATE)."""
        self.publish_cost += COST_SMOOTHING * (cost - self.publish_cost)
        self.period = min(max(self.asked_period, self.publish_cost / PUBLISH_SHARE),
                          max(self.asked_period, 1.0 / MIN_PUBLISH_RATE))

    def _worth_publishing(self, now: float) -> bool:
        """True while running, and for a still simulation when an event was applied, its
        time moved, or ``IDLE_PUBLISH_PERIOD`` has passed since the last publish."""
        if not self.paused and self.simulation.running:
            return True
        return self._changed or self.simulation.time != self._published_time or \
            now - self._last_publish >= IDLE_PUBLISH_PERIOD

    def _run(self) -> None:
        next_frame = time.perf_counter()
        self._reanchor(next_frame)
        while not self._stop.is_set():
            now = time.perf_counter()
            self.apply_events(now)
            try:
                self.advance(now, now + STEP_SHARE * self.period)
            except ModelError as error:  # a refused rebuild: said on the page, no traceback
                self.on_error(str(error))
            except Exception as error:
                traceback.print_exc()
                self.on_error(f"the simulation stopped: {type(error).__name__}: {error}")
                self.paused = True
            now = time.perf_counter()
            if now >= next_frame and self._worth_publishing(now):
                self._changed = False
                self._last_publish = now
                self._published_time = self.simulation.time
                self._record(now)
                self.frames_published += 1
                try:
                    self.publish(self.simulation.snapshot(), self.stats())
                except ModelError as error:
                    self.on_error(str(error))
                except Exception as error:
                    traceback.print_exc()
                    self.on_error(f"drawing failed: {type(error).__name__}: {error}")
                self._follow_cost(time.perf_counter() - now)
            if now >= next_frame:
                next_frame += self.period
                if next_frame < now - 3 * self.period:  # far behind: skip, do not burst
                    next_frame = now + self.period
            idle = next_frame - time.perf_counter()
            if self.paused or not self.simulation.running:
                self.events.wait(max(0.0, idle))
            elif idle > 0.0:
                # Sleep until the next frame or until the paced target asks for a step.
                time.sleep(min(idle, 0.002))
