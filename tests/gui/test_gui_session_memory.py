"""Memory per session opened and closed (issue 13's soak, in a minute): tabs
(``tab_client.TabClient``) open one after another, each rides the Time trial (the point-mass
prediction, the tyre plant, the turn follower) and a trail change, and closes. Resident memory
after the first session must not grow by more than 3 MB per further session: the soak's
98 MB (against 50 MB) was the point-mass kernel's first load (numba, about 100 MB) at the
first time trial after its warm-up, now done when the workbench starts."""

from __future__ import annotations

import gc
import time

import pytest
from tab_client import TabClient
from test_gui_soak import free_port, resident_mb

from workbench.gui.app import Workbench, WorkbenchOptions
from workbench.gui.events import SetValue
from workbench.gui.simulation import SELF_STABILITY, TIME_TRIAL

SESSIONS = 5
PER_SESSION_MB = 3.0


def ride_one_tab(bench: Workbench, index: int, scenario: str = TIME_TRIAL) -> None:
    tab = TabClient(bench.url)
    try:
        deadline = time.monotonic() + 60.0
        while True:
            sessions = [s for s in list(bench.sessions.sessions.values()) if s is not None]
            if sessions:
                break
            assert time.monotonic() < deadline, "no session built"
            time.sleep(0.05)
        session = sessions[0]
        session.events.post(SetValue("scenario", scenario))
        session.events.post(SetValue("trail", 0.06 + 0.005 * index))
        deadline = time.monotonic() + 60.0
        while not (session.simulation.settings.scenario == scenario and
                   session.simulation.time > 0.5):
            assert time.monotonic() < deadline, "the time trial did not run"
            time.sleep(0.05)
    finally:
        tab.close()
    deadline = time.monotonic() + 30.0
    while bench.sessions.freed <= index:
        assert time.monotonic() < deadline, "the closed tab's session was not freed"
        time.sleep(0.05)


@pytest.mark.slow  # about a minute: five tabs in turn on the DART tyre plant
def test_sessions_opened_and_closed_do_not_grow_memory():
    bench = Workbench(WorkbenchOptions(port=free_port(), max_sessions=2)).start()
    try:
        ride_one_tab(bench, 0, SELF_STABILITY)  # a first tab, no time trial yet
        gc.collect()
        baseline = resident_mb()
        for index in range(1, SESSIONS + 1):
            ride_one_tab(bench, index)
            gc.collect()
            print(f"after session {index}: {resident_mb() - baseline:+.1f} MB")
        growth = resident_mb() - baseline
    finally:
        bench.stop()
    print(f"resident memory growth over {SESSIONS} sessions: {growth:.1f} MB")
    assert growth < PER_SESSION_MB * SESSIONS, f"grew {growth:.1f} MB"


def test_time_trial_resets_return_their_memory():
    """Issue 13's soak grew 107 MB in 600 s: every Reset of the time trial left about 0.6 MB of
    the process's memory behind (24.5 MB for 40 resets, measured), the old plant's loads
    freed by the cyclic garbage collector with the plant (the plant refers to itself). With
    the old plant's loads removed at the Reset (``BicyclePlant.remove_loads``): 30 resets
    after 5 for warm-up grow resident memory by under 8 MB once freed pages are returned
    (measured +0.6 MB; +22.5 MB without the removal)."""
    from workbench.gui.app import Workbench as Bench
    from workbench.gui.events import Reset
    from workbench.gui.sessions import release_freed_memory

    bench = Bench(WorkbenchOptions(port=free_port(), max_sessions=1))
    simulation = bench.make_simulation()
    simulation.apply(SetValue("scenario", TIME_TRIAL))
    for _ in range(5):
        simulation.apply(Reset())
        simulation.step(20)
    release_freed_memory()  # gc, then the C allocator's free pages back (malloc_trim)
    before = resident_mb()
    for _ in range(30):
        simulation.apply(Reset())
        simulation.step(20)
    release_freed_memory()
    growth = resident_mb() - before
    print(f"30 time-trial resets: resident memory {growth:+.1f} MB")
    assert growth < 8.0
