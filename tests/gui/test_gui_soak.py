"""Soak test of the browser workbench: several concurrent sessions (``SOAK_SESSIONS``, default
4 websocket tabs) driven by random slider moves, pushes, pauses, resets and scenario changes,
with tabs closing and opening, for about ten minutes (``SOAK_SECONDS``, default 600), events
posted from a thread exactly as viser's callback threads post them. Run on demand:
``python -m pytest -m soak tests/gui/test_gui_soak.py``.
"""

from __future__ import annotations

import asyncio
import os
import random
import socket
import time

import pytest
from tab_client import TabClient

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
"""Largest message a running tab may receive once its page is built (the stream)."""

SETTLE = 5.0
"""Seconds after a tab's session finished building its page (``Session.build_plots``) from
which its messages count as the stream: the page's own parts (plots, hidden tabs, the 38 KiB
course mesh) go out while it is built, and under load (~19 on 2 cores) later than 5 s after
the tab opened."""

OPEN_TIMEOUT = 60.0
"""Seconds a new tab's websocket handshake may take: the soak measures the event loop's
longest stall (``LoopStalls``) and fails if it reaches this."""


class LoopStalls:
    """The longest delay of a 50 ms heartbeat on the server's event loop (a stall: the loop
    busy, or the interpreter lock held elsewhere), and when the stalls over 1 s happened."""

    BEAT = 0.05

    def __init__(self, event_loop: asyncio.AbstractEventLoop) -> None:
        self.longest = 0.0
        self.over_1s: list[tuple[float, float]] = []
        self._future = asyncio.run_coroutine_threadsafe(self._beat(), event_loop)

    async def _beat(self) -> None:
        while True:
            before = time.monotonic()
            await asyncio.sleep(self.BEAT)
            stall = time.monotonic() - before - self.BEAT
            self.longest = max(self.longest, stall)
            if stall > 1.0:
                self.over_1s.append((before, stall))

    def stop(self) -> None:
        self._future.cancel()


def wait_until(condition, what: str) -> None:
    deadline = time.monotonic() + OPEN_TIMEOUT
    while not condition():
        assert time.monotonic() < deadline, f"{what} within {OPEN_TIMEOUT:.0f} s"
        time.sleep(0.05)


def open_tab(bench, tabs: list, client_of: dict) -> None:
    """Open a tab and learn its client id (the id its session is reserved under); a tab the
    server refused (full) fails the soak."""
    before = set(bench.sessions.sessions) | set(bench.sessions.refused)
    tab = TabClient(bench.url, open_timeout=OPEN_TIMEOUT)
    tabs.append(tab)
    def new_ids() -> set:
        return (set(bench.sessions.sessions) | set(bench.sessions.refused)) - before

    wait_until(new_ids, "the server took the new tab")
    refused = set(bench.sessions.refused) - before
    assert not refused, "the server was full for a tab opened after another was closed"
    client_of[id(tab)] = new_ids().pop()


def close_tab(tab: TabClient) -> None:
    """Close a tab; the next visitor arrives at once (the server gives it the closed tab's
    place when that disconnect is handled: ``sessions.FULL_GRACE``)."""
    tab.close()


def test_concurrent_sessions_driven_at_random_for_ten_minutes(capfd):
    """Issue 13's soak: SESSIONS websocket tabs (``tab_client.TabClient``), each session
    driven by random slider moves, pushes, pauses, resets and scenario changes (falls come
    by themselves), and now and then a tab closed and a new one opened. Passes with no
    traceback in the log, no unexpected error, resident memory growth under 50 MB after
    the warm-up, every message from ``SETTLE`` s after a tab's page was built under 50 KiB,
    every session still publishing, the event loop never stalled for ``OPEN_TIMEOUT``;
    prints each session's real-time factor over its whole life (``RunTotals``), the largest
    stream message with its message types, and the event loop's longest stall."""
    from workbench.gui.app import Workbench, WorkbenchOptions

    bench = Workbench(WorkbenchOptions(port=free_port(), max_sessions=SESSIONS)).start()
    stalls = LoopStalls(bench.server.get_event_loop())
    rng = random.Random(7)
    tabs: list[TabClient] = []
    client_of: dict[int, int] = {}  # id(tab) -> client id
    built_at: dict[int, float] = {}  # client id -> when the soak saw its page built
    totals: dict[int, object] = {}  # client id -> its loop's latest RunTotals
    unexpected: list[str] = []
    everyone: list[TabClient] = []
    try:
        for _ in range(SESSIONS):
            open_tab(bench, tabs, client_of)
        start = time.monotonic()
        baseline = None
        while time.monotonic() - start < SOAK_SECONDS:
            live = dict(bench.sessions.sessions)
            for client, session in live.items():
                if session is not None:
                    built_at.setdefault(client, time.monotonic())
                    totals[client] = session.loop.totals()
            sessions = [s for s in live.values() if s is not None]
            if sessions:
                rng.choice(sessions).events.post(random_event(rng))
            if rng.random() < 0.01:  # a tab closes, a new visitor arrives
                gone = tabs.pop(rng.randrange(len(tabs)))
                close_tab(gone)
                everyone.append(gone)
                open_tab(bench, tabs, client_of)
            time.sleep(rng.uniform(0.02, 0.3))
            now = time.monotonic()
            if baseline is None and now - start > WARM_UP:
                baseline = resident_mb()
        wait_until(lambda: all(dict(bench.sessions.sessions).values()),
                   "the last tab's page built")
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
        sessions = {c: s for c, s in bench.sessions.sessions.items() if s is not None}
        totals.update({c: s.loop.totals() for c, s in sessions.items()})
        alive = [s.loop.alive for s in sessions.values()]
    finally:
        stalls.stop()
        for tab in tabs:
            tab.close()
        bench.stop()
    everyone += tabs
    stream = [(size, when, types) for tab in everyone if client_of.get(id(tab)) in built_at
              for when, size, types in tab.largest
              if when > built_at[client_of[id(tab)]] + SETTLE]
    stream += [(size, when, ()) for tab in everyone if client_of.get(id(tab)) in built_at
               for when, size in tab.sizes if when > built_at[client_of[id(tab)]] + SETTLE]
    largest, _, parts = max(stream, default=(0, 0.0, ()), key=lambda item: item[0])
    biggest = sorted(parts, key=lambda part: -part[1])[:4]
    log = capfd.readouterr()
    print(f"\nsoak {SOAK_SECONDS:.0f} s, {SESSIONS} sessions at a time, {len(totals)} in all, "
          f"load average {os.getloadavg()[0]:.1f}: memory growth {growth:.1f} MB, largest "
          f"stream message {largest / 1024:.1f} KiB "
          f"({len(parts)} messages, the largest {', '.join(f'{k} {b} B' for k, b in biggest)}), "
          f"event loop's longest stall {stalls.longest:.2f} s "
          f"({len(stalls.over_1s)} over 1 s)")
    print("stalls over 1 s (s after the soak's start, length): " + " ".join(
        f"{when - start:.0f}:{stall:.1f}" for when, stall in stalls.over_1s))
    print("real-time factor per session (simulated s / running wall s; share of the "
          "speed asked; running wall s):")
    for client, total in totals.items():
        print(f"  session {client}: {total.real_time_factor:.2f} ({total.share_of_asked:.2f} "
              f"of asked) over {total.running_wall:.0f} s")
    assert all(alive) and len(alive) == SESSIONS
    assert "Traceback" not in log.err + log.out
    assert unexpected == []
    assert growth < 50.0, f"resident memory grew by {growth:.1f} MB"
    assert largest < FRAME_LIMIT
    assert stalls.longest < OPEN_TIMEOUT
