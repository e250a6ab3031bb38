"""Soak test of the browser workbench: several concurrent sessions (``SOAK_SESSIONS``, default
4 websocket tabs) driven by random slider moves, pushes, pauses, resets and scenario changes,
with tabs closing and opening, for about ten minutes (``SOAK_SECONDS``, default 600), events
posted from a thread exactly as viser's callback threads post them. Run on demand:
``python -m pytest -m soak tests/gui/test_gui_soak.py``.
"""

from __future__ import annotations

import os
import random
import socket
import time

import pytest

from workbench.gui.events import Push, Reset, SetPaused, SetSpeedFactor, SetValue
from workbench.gui.simulation import LIMITS, SCENARIOS

pytestmark = pytest.mark.soak

SOAK_SECONDS = float(os.environ.get("SOAK_SECONDS", "600"))
WARM_UP = min(30.0, SOAK_SECONDS / 4)


def resident_mb() -> float:
    """Resident set size of this process (MB), from /proc."""
    with open("/proc/self/statm") as handle:
        pages = int(handle.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def random_event(rng: random.Random):
    roll = rng.random()
    if roll < 0.6:
        name = rng.choice(sorted(LIMITS))
        limit = LIMITS[name]
        value = rng.choice([limit.low, limit.high, rng.uniform(limit.low, limit.high)])
        return SetValue(name, round(value / limit.step) * limit.step)
    if roll < 0.75:
        return Push(force=rng.uniform(-50.0, 50.0))
    if roll < 0.9:
        return Reset()
    if roll < 0.93:
        return SetSpeedFactor(rng.choice([0.25, 1.0, 2.0]))
    if roll < 0.97:
        return SetValue("scenario", rng.choice(SCENARIOS))
    return SetPaused(rng.random() < 0.3)


SESSIONS = int(os.environ.get("SOAK_SESSIONS", "4"))
FRAME_LIMIT = 50 * 1024
"""Largest message a running tab may receive after its first seconds (the scene itself)."""


def test_concurrent_sessions_driven_at_random_for_ten_minutes(capfd):
    """Issue 13's soak: SESSIONS websocket tabs (``tab_client.TabClient``), each session
    driven by random slider moves, pushes, pauses, resets and scenario changes (falls come
    by themselves), and now and then a tab closed and a new one opened. Passes with no
    traceback in the log, no unexpected error, resident memory growth under 50 MB after
    the warm-up, every message after a tab's first 5 s under 50 KiB, every session still
    publishing; prints each session's real-time factor."""
    from tab_client import TabClient

    from workbench.gui.app import Workbench, WorkbenchOptions

    bench = Workbench(WorkbenchOptions(port=free_port(), max_sessions=SESSIONS)).start()
    rng = random.Random(7)
    tabs = [TabClient(bench.url) for _ in range(SESSIONS)]
    opened = {id(tab): time.monotonic() for tab in tabs}
    unexpected: list[str] = []
    largest = 0
    rates: list[float] = []
    try:
        start = time.monotonic()
        baseline = None
        while time.monotonic() - start < SOAK_SECONDS:
            sessions = [s for s in list(bench.sessions.sessions.values()) if s is not None]
            if sessions:
                rng.choice(sessions).events.post(random_event(rng))
            if rng.random() < 0.01:  # a tab closes, a new visitor arrives
                gone = tabs.pop(rng.randrange(len(tabs)))
                gone.close()
                tab = TabClient(bench.url)
                tabs.append(tab)
                opened[id(tab)] = time.monotonic()
            time.sleep(rng.uniform(0.02, 0.3))
            now = time.monotonic()
            if baseline is None and now - start > WARM_UP:
                baseline = resident_mb()
        for tab in tabs:
            settled = opened[id(tab)] + 5.0
            largest = max([largest, *(size for when, size in tab.sizes if when > settled)])
        for session in [s for s in bench.sessions.sessions.values() if s is not None]:
            unexpected += [e for e in session.errors if not e.startswith("field ")
                           and "must be" not in e and "next Reset" not in e]
            for event in (SetPaused(False), SetSpeedFactor(1.0),
                          SetValue("scenario", SCENARIOS[0]), SetValue("trail", 0.056),
                          SetValue("head_angle_deg", 72.0), SetValue("launch_speed", 5.0),
                          Reset()):
                session.events.post(event)
        growth = resident_mb() - (baseline or resident_mb())
        time.sleep(4.0)
        sessions = [s for s in bench.sessions.sessions.values() if s is not None]
        rates = [s.loop.stats().simulation_rate for s in sessions]
        assert all(s.loop.alive for s in sessions) and len(sessions) == SESSIONS
    finally:
        for tab in tabs:
            tab.close()
        bench.stop()
    log = capfd.readouterr()
    print(f"soak {SOAK_SECONDS:.0f} s, {SESSIONS} sessions: memory growth {growth:.1f} MB, "
          f"largest message {largest / 1024:.1f} KiB, real-time factor per session "
          f"{' '.join(f'{r:.2f}' for r in rates)}")
    assert "Traceback" not in log.err + log.out
    assert unexpected == []
    assert growth < 50.0, f"resident memory grew by {growth:.1f} MB"
    assert largest < FRAME_LIMIT
