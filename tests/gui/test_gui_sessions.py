"""A session per visitor (issue 13 part 1) and bounded streams (part 2), at the websocket
level: each ``TabClient`` is what viser takes for a browser tab (``tab_client.py``), so many
fit on two cores where headless Chromium fits two or three; the browser sequences are in
``test_gui_classroom_browser.py``. The linear stand-in plant keeps these tests fast."""

from __future__ import annotations

import gc
import os
import time

import pytest
from gui_stand_in import LinearStandInPlant
from tab_client import TabClient
from waiting import free_port
from waiting import wait_for as wait_until

from workbench.gui.app import Workbench, WorkbenchOptions
from workbench.gui.events import Push, SetPaused, SetValue
from workbench.gui.plots import MAX_SAMPLES
from workbench.gui.sessions import FULL_GRACE, FULL_MESSAGE, PLOTS_DELAY


def wait_for(condition, timeout: float = 20.0, interval: float = 0.05):
    """``waiting.wait_for`` with this module's longer default timeout."""
    return wait_until(condition, timeout, interval)


TABS = 10
"""The issue's classroom: ten tabs at once."""


def resident_mb() -> float:
    with open("/proc/self/statm") as handle:
        pages = int(handle.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


@pytest.fixture
def bench():
    workbench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark", course=None,
                                           max_sessions=TABS, publish_rate=20.0),
                          plant_factory=LinearStandInPlant).start()
    tabs: list[TabClient] = []
    workbench.tabs = tabs
    yield workbench
    for tab in tabs:
        tab.close()
    workbench.stop()


def open_tabs(bench, n: int) -> list[TabClient]:
    tabs = [TabClient(bench.url) for _ in range(n)]
    bench.tabs.extend(tabs)
    return tabs


def sessions_of(bench):
    return wait_for(lambda: [s for s in bench.sessions.sessions.values() if s is not None]
                    if len(bench.sessions) and all(bench.sessions.sessions.values()) else None)


def test_ten_tabs_each_run_their_own_simulation_and_trail():
    """Ten tabs: ten simulations, each with the trail its own tab set (0.02 to 0.065 m), each
    advancing; no tab's change reaches another."""
    bench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark", course=None,
                                       max_sessions=TABS, publish_rate=20.0),
                      plant_factory=LinearStandInPlant).start()
    tabs = [TabClient(bench.url) for _ in range(TABS)]
    try:
        wait_for(lambda: len(bench.sessions) == TABS and all(bench.sessions.sessions.values()),
                 timeout=60.0)
        sessions = list(bench.sessions.sessions.values())
        assert len({id(s.simulation) for s in sessions}) == TABS
        trails = [0.02 + 0.005 * k for k in range(TABS)]
        for session, trail in zip(sessions, trails):
            session.events.post(SetValue("trail", trail))
        wait_for(lambda: all(abs(s.simulation.model.benchmark.c - t) < 1e-12
                             for s, t in zip(sessions, trails)), timeout=30.0)
        times = [s.simulation.time for s in sessions]
        wait_for(lambda: all(s.simulation.time > t + 0.2 for s, t in zip(sessions, times)),
                 timeout=30.0)
        assert [s.simulation.model.benchmark.c for s in sessions] == pytest.approx(trails)
        assert all(tab.received_since(0.0) for tab in tabs)  # every tab is streamed to
    finally:
        for tab in tabs:
            tab.close()
        bench.stop()


@pytest.mark.slow  # about 27 s (tabs opened and closed): CI runs it, `pytest -m slow`
def test_a_closed_tab_frees_its_simulation_and_memory(bench):
    """Closing a tab stops its loop and drops its session; opening and closing 20 tabs after
    a warm-up leaves resident memory within 10 MB (issue 13). The server hands a closed
    session's freed memory back to the system (``sessions.release_freed_memory``): without
    that, glibc kept it and this grew 8-27 MB with nothing leaked."""
    first, _second = open_tabs(bench, 2)
    wait_for(lambda: len(bench.sessions) == 2 and all(bench.sessions.sessions.values()))
    session = bench.sessions.session(min(bench.sessions.sessions))
    first.close()
    wait_for(lambda: len(bench.sessions) == 1 and bench.sessions.freed == 1)
    assert not session.loop.alive and session.closing

    def cycle() -> None:
        freed = bench.sessions.freed
        tab = TabClient(bench.url)
        wait_for(lambda: len(bench.sessions) == 2 and all(bench.sessions.sessions.values()))
        tab.close()
        wait_for(lambda: len(bench.sessions) == 1 and bench.sessions.freed == freed + 1)

    for _ in range(5):
        cycle()
    gc.collect()
    baseline = resident_mb()
    for _ in range(20):
        cycle()
    gc.collect()
    growth = resident_mb() - baseline
    print(f"resident memory after 20 more tabs opened and closed: {growth:+.1f} MB")
    assert growth < 10.0


def test_a_tab_gets_its_panel_and_bicycle_before_its_plots(bench):
    """First paint (issue 13 part 6): the panel ("Trail (m)") and the bicycle's bodies (the
    "ellipsoid" nodes) reach a tab in an earlier websocket message than its plots panel
    ("Roll and steer (deg)"), which the server builds ``PLOTS_DELAY`` s later, so a browser
    can draw the controls before it lays out seven plots."""
    (tab,) = open_tabs(bench, 1)
    sessions_of(bench)
    wait_for(lambda: tab.saw("Roll and steer (deg)"))

    def first(text: str) -> int:
        return next(k for k, message in enumerate(list(tab.texts)) if text.encode() in message)

    assert PLOTS_DELAY > 0
    assert first("Trail (m)") < first("Roll and steer (deg)")
    assert first("ellipsoid") < first("Roll and steer (deg)")


def test_a_tab_beyond_the_limit_is_told_the_server_is_full():
    bench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark", course=None,
                                       max_sessions=2), plant_factory=LinearStandInPlant)
    tabs = [TabClient(bench.url) for _ in range(3)]
    try:
        wait_for(lambda: len(bench.sessions) == 2 and len(bench.sessions.refused) == 1)
        assert FULL_MESSAGE.startswith("### The server is full")
        refused = wait_for(lambda: [t for t in tabs if t.saw("The server is full")])
        assert len(refused) == 1
        assert not any(t.saw("The server is full") for t in tabs if t is not refused[0])
    finally:
        for tab in tabs:
            tab.close()
        bench.stop()


def test_a_tab_opened_as_another_closes_gets_its_place():
    """A visitor at the limit who closes a tab and at once opens another (a reload) gets a
    session, not "server full": the new tab waits up to ``FULL_GRACE`` for the closed tab's
    disconnect (before, it was refused when it arrived first, as here, where the new tab
    connects just before the old one closes)."""
    bench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark", course=None,
                                       max_sessions=1), plant_factory=LinearStandInPlant)
    first = TabClient(bench.url)
    later = None
    try:
        wait_for(lambda: len(bench.sessions) == 1 and all(bench.sessions.sessions.values()))
        (old,) = bench.sessions.sessions
        later = TabClient(bench.url)  # arrives before the server has handled the close ...
        first.close()  # ... of the tab it replaces
        wait_for(lambda: any(c != old and s is not None
                             for c, s in dict(bench.sessions.sessions).items()))
        assert not bench.sessions.refused and not later.saw("The server is full")
        assert FULL_GRACE >= 1.0
    finally:
        for tab in (first, later):
            if tab is not None:
                tab.close()
        bench.stop()


@pytest.mark.parametrize("still", ["paused", "fallen"])
def test_a_still_simulation_streams_almost_nothing(bench, still):
    """Issue 13 measured frames growing from 25 to 153 KiB over 60 s paused and 1.2 MB/s
    from a fallen bicycle. Still for 10 s here: every message under 50 KiB, under 5 KiB/s
    in all, and the plot buffers no longer than before."""
    (tab,) = open_tabs(bench, 1)
    (session,) = sessions_of(bench)
    wait_for(lambda: session.simulation.time > 1.0)
    if still == "paused":
        session.events.post(SetPaused(True))
        wait_for(lambda: session.loop.paused)
    else:
        session.events.post(SetValue("launch_speed", 1.0))
        time.sleep(0.3)
        session.events.post(Push(force=60.0))
        wait_for(lambda: session.simulation.status == "fallen", timeout=30.0)
    time.sleep(1.0)
    samples = len(session.roll_steer.samples)
    start = time.monotonic()
    time.sleep(10.0)
    sizes = tab.received_since(start)
    rate = sum(sizes) / (time.monotonic() - start)
    print(f"{still}: {len(sizes)} messages, largest {max(sizes, default=0)} B, "
          f"{rate:.0f} B/s")
    assert max(sizes, default=0) < 50 * 1024
    assert rate < 5 * 1024
    assert len(session.roll_steer.samples) == samples <= MAX_SAMPLES


def test_presenter_mode_is_one_simulation_for_every_tab():
    bench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark", course=None,
                                       shared=True), plant_factory=LinearStandInPlant).start()
    tabs = [TabClient(bench.url) for _ in range(3)]
    try:
        wait_for(lambda: len(bench.server.get_clients()) == 3)
        assert bench.sessions is None and bench.simulation is bench.shared.simulation
        time.sleep(1.0)
        assert all(sum(t.received_since(time.monotonic() - 1.0)) > 0 for t in tabs)
    finally:
        for tab in tabs:
            tab.close()
        bench.stop()
