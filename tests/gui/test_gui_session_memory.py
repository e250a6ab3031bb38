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
