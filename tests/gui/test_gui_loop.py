"""The workbench's simulation loop and event queue, without a browser or a plant.

A counting stand-in for the simulation checks the loop's contract: real-time pacing with a
speed factor, pause, events applied between steps in order, refused values reported instead
of raised, and a bug in stepping reported without killing the loop.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from workbench.core.errors import ModelError
from workbench.gui.events import EventQueue, Push, Reset, SetPaused, SetSpeedFactor, SetValue
from workbench.gui.loop import SimulationLoop


class CountingSimulation:
    """Steps a clock; records applied events; can be told to fail."""

    def __init__(self, dt: float = 0.001) -> None:
        self.dt = dt
        self.time = 0.0
        self.applied: list[object] = []
        self.fail_on_step = False
        self.running = True
        self.lock = threading.Lock()

    def apply(self, event: object) -> None:
        if isinstance(event, SetValue) and event.value == "bad":
            raise ModelError("must be a number", field=event.field, value=event.value)
        self.applied.append(event)

    def step(self, n: int) -> None:
        if self.fail_on_step:
            raise RuntimeError("boom")
        self.time += n * self.dt

    def snapshot(self) -> float:
        return self.time


def run_loop(simulation: CountingSimulation, seconds: float, **options) -> tuple[
        SimulationLoop, list[float], list[str]]:
    frames: list[float] = []
    errors: list[str] = []
    loop = SimulationLoop(simulation, EventQueue(), publish=lambda s, stats: frames.append(s),
                          on_error=errors.append, **options)
    loop.start()
    time.sleep(seconds)
    loop.stop()
    return loop, frames, errors


def test_queue_coalesces_repeated_settings_and_keeps_order():
    queue = EventQueue()
    queue.post(SetValue("trail", 0.05))
    queue.post(Push())
    queue.post(SetValue("trail", 0.06))
    queue.post(Reset())
    queue.post(SetSpeedFactor(0.5))
    queue.post(SetSpeedFactor(2.0))
    assert queue.drain() == [Push(), SetValue("trail", 0.06), Reset(), SetSpeedFactor(2.0)]
    assert queue.drain() == []


def test_queue_is_safe_from_many_threads():
    queue = EventQueue()
    threads = [threading.Thread(target=lambda: [queue.post(Push()) for _ in range(200)])
               for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(queue.drain()) == 800


@pytest.mark.parametrize("factor", [1.0, 0.25, 2.0])
def test_loop_paces_simulated_time_to_wall_time_times_factor(factor):
    """Over 0.6 s of wall time the clock advances factor x 0.6 s (within 0.1 s of wall time:
    start-up and the last frame), and frames are published at about 30 Hz."""
    simulation = CountingSimulation()
    start = time.perf_counter()
    loop, frames, errors = run_loop(simulation, 0.6, speed_factor=factor)
    wall = time.perf_counter() - start
    assert errors == []
    assert simulation.time == pytest.approx(factor * wall, abs=0.1 * factor + 0.01)
    assert 12 <= len(frames) <= 22


def test_pause_stops_the_clock_and_publishes_only_what_changed():
    """Issue 13: a paused simulation streamed 30 frames a second of nothing new. Paused for
    2.3 s it publishes its first frame and one a second (IDLE_PUBLISH_PERIOD) after: 3, not
    the 69 of 30 Hz; an event (a slider move) is published within a frame period."""
    simulation = CountingSimulation()
    frames: list[float] = []
    loop = SimulationLoop(simulation, EventQueue(), publish=lambda s, stats: frames.append(s),
                          paused=True)
    loop.start()
    try:
        time.sleep(2.3)
        assert simulation.time == 0.0
        assert 2 <= len(frames) <= 4
        before = len(frames)
        loop.events.post(SetValue("trail", 0.05))
        deadline = time.monotonic() + 0.5
        while len(frames) == before and time.monotonic() < deadline:
            time.sleep(0.005)
        assert len(frames) == before + 1
    finally:
        loop.stop()


def test_events_apply_between_steps_and_refusals_are_reported():
    simulation = CountingSimulation()
    errors: list[str] = []
    loop = SimulationLoop(simulation, EventQueue(), publish=lambda s, stats: None,
                          on_error=errors.append)
    loop.events.post(SetValue("trail", 0.05))
    loop.events.post(SetValue("power", "bad"))
    loop.events.post(SetPaused(True))
    loop.events.post(Push())
    loop.apply_events(time.perf_counter())
    assert simulation.applied == [SetValue("trail", 0.05), Push()]
    assert loop.paused
    assert len(errors) == 1 and "power" in errors[0]


def test_a_failing_step_is_reported_and_the_loop_survives():
    simulation = CountingSimulation()
    simulation.fail_on_step = True
    loop, frames, errors = run_loop(simulation, 0.3)
    assert any("RuntimeError: boom" in e for e in errors)
    assert loop.paused and 1 <= len(frames) <= 3  # paused: published, then still


def test_a_slow_simulation_is_reanchored_instead_of_running_behind():
    """A simulation at a fifth of real time: the loop reports about 0.2 and does not
    accumulate lag (each pass still publishes)."""
    class Slow(CountingSimulation):
        def step(self, n: int) -> None:
            time.sleep(n * self.dt * 5)
            super().step(n)

    simulation = Slow()
    loop, frames, errors = run_loop(simulation, 1.2)
    assert 0.1 < loop.stats().simulation_rate < 0.3
    assert len(frames) >= 20


def test_run_totals_count_the_whole_run_and_only_the_running_time():
    """Issue 13's soak reports each session's real-time factor over the whole run: a
    simulation at a fifth of real time has a factor of about 0.2 (and 0.2 of what was asked)
    over 1.2 s, across a reset that sets its clock back; half a second paused adds no
    running wall time."""
    class Slow(CountingSimulation):
        def apply(self, event: object) -> None:
            if isinstance(event, Reset):
                self.time = 0.0
            super().apply(event)

        def step(self, n: int) -> None:
            time.sleep(n * self.dt * 5)
            super().step(n)

    simulation = Slow()
    events = EventQueue()
    loop = SimulationLoop(simulation, events, publish=lambda s, stats: None)
    loop.start()
    time.sleep(0.6)
    events.post(Reset())
    time.sleep(0.6)
    events.post(SetPaused(True))
    time.sleep(0.5)
    loop.stop()
    totals = loop.totals()
    assert 0.1 < totals.real_time_factor < 0.3
    assert 0.1 < totals.share_of_asked < 0.3
    assert totals.running_wall == pytest.approx(1.2, abs=0.15)
    assert totals.simulated > simulation.time + 0.05  # the time stepped before the reset counts


def test_costly_frames_lower_the_publishing_rate_and_the_ride_stays_even():
    """Issue 13 ("scene updates at the frame rate the client keeps up with ... the simulation
    slows evenly instead of stuttering"): a publish that waits 40 ms for the event loop (four
    busy tabs) asked at 30 Hz would leave the simulation thread waiting most of the time.
    The period follows the cost: at most PUBLISH_SHARE (1/4) of the wall time publishing, so
    about 6 frames a second instead of 30; simulated time keeps pace with wall time, and every
    0.5 s of wall time advances it about evenly. Cheap frames again bring 30 Hz back."""
    simulation = CountingSimulation()
    frames: list[tuple[float, float]] = []
    cost = {"wait": 0.04}

    def publish(snapshot: float, stats: object) -> None:
        frames.append((time.perf_counter(), snapshot))
        time.sleep(cost["wait"])

    loop = SimulationLoop(simulation, EventQueue(), publish=publish, publish_rate=30.0)
    loop.start()
    try:
        time.sleep(3.0)
        slow = [f for f in frames if f[0] > frames[0][0] + 1.0]  # after the average settles
        rate = (len(slow) - 1) / (slow[-1][0] - slow[0][0])
        assert 4.0 <= rate <= 7.5  # 1 / (0.04 s / 0.25) = 6.25 Hz
        assert loop.period == pytest.approx(0.16, rel=0.25)
        simulated = (slow[-1][1] - slow[0][1]) / (slow[-1][0] - slow[0][0])
        assert simulated == pytest.approx(1.0, abs=0.1)
        gaps = np.diff([t for _, t in slow])  # simulated time between frames: even
        assert gaps.max() < 2.0 * np.median(gaps)
        cost["wait"] = 0.0
        time.sleep(2.5)
        fast = [f for f in frames if f[0] > frames[-1][0] - 1.0]
        assert len(fast) >= 22  # back near the asked 30 Hz
        assert loop.period == pytest.approx(1.0 / 30.0, rel=0.05)
    finally:
        loop.stop()
