"""Issue 13's classroom sequences in headless Chromium, a session per tab (the default).

- fall -> change the trail -> Reset runs the new bicycle (its weave speed on the page, upright);
- paused 60 s and fallen 60 s: every websocket frame under 50 KiB, a click answered in 1 s;
- two tabs, each with its own trail, neither affecting the other; closing one frees its
  simulation; a tab beyond ``--max-sessions`` reads that the server is full.

Ten tabs at once do not fit SwiftShader on two cores in reasonable time: the ten-tab
isolation, memory and stream-size checks are at the websocket level in
``test_gui_sessions.py``. The 60 s still-page test is also marked slow.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from tab_client import TabClient
from test_gui_browser import (
    CHROMIUM,
    OPEN_TIMEOUT_MS,
    PAGES,
    free_port,
    open_page,
    set_slider,
    wait_for,
)
from waiting import wait_for_text

from workbench.gui.app import Workbench, WorkbenchOptions

pytestmark = [pytest.mark.browser,
              pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="no /usr/bin/chromium")]

STILL_SECONDS = 60.0
"""How long the page stays paused, then fallen (issue 13: 60 s each)."""

TWO_TAB_VIEWPORT = (640, 480)
"""Page size of the two-tab test (pixels; SwiftShader's cost grows with them)."""

FRAME_LIMIT = 50 * 1024
"""Largest websocket frame allowed while still (issue 13: frames had grown to 153 KiB)."""


@pytest.fixture(scope="module")
def classroom():
    """Sessions per tab, benchmark bicycle, real plant; stderr silencing off as in
    ``test_gui_browser``."""
    from contextlib import nullcontext

    import workbench.plant.plant as plant_module

    patch = pytest.MonkeyPatch()
    patch.setattr(plant_module, "silenced_stderr", nullcontext)
    bench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark", course=None,
                                       publish_rate=20.0, max_sessions=3)).start()
    yield bench
    bench.stop()
    patch.undo()


def newest_session(bench):
    """The session of the tab opened last (client ids increase)."""
    return wait_for(lambda: bench.sessions.session(max(bench.sessions.sessions))
                    if bench.sessions.sessions else None, timeout=30.0)


def page_text(page) -> str:
    return page.evaluate("document.body.innerText")


def record_frames(page) -> list[tuple[float, int]]:
    """(monotonic time, bytes) of every websocket frame the page receives from now on."""
    frames: list[tuple[float, int]] = []
    page.on("websocket", lambda ws: ws.on(
        "framereceived", lambda payload: frames.append((time.monotonic(), len(payload)))))
    return frames


def press(page, button: str) -> None:
    """Click ``button`` by dispatching the click to it: under SwiftShader on a loaded machine
    a page can render so few frames that playwright's "stable" check (two animation frames
    with the same box) times out although the button is there."""
    page.get_by_role("button", name=button).dispatch_event("click")


def click_answered_within(page, button: str, text: str) -> float:
    """Seconds from clicking ``button`` until the page shows ``text``."""
    start = time.monotonic()
    press(page, button)
    wait_for_text(page, text, 20000)
    return time.monotonic() - start


def test_fall_change_the_trail_reset_runs_the_new_bicycle(browser, classroom, pages):
    """Issue 13's lesson step. Negative trail (-0.1 m) makes the benchmark bicycle fall (Reset
    launches it with the 0.5 rad/s roll rate of Meijaard 2007 Fig. 4); the
    trail then set to 0.04 m after the fall is the bicycle Reset launches: the page's weave
    speed changes from 4.29 m/s (Meijaard 2007 Table 2, c = 0.08 m) and the new bicycle is
    upright and running."""
    page = open_page(browser, classroom)
    session = newest_session(classroom)
    assert "Weave speed 4.29 m/s" in page_text(page)
    set_slider(page, "Trail (m)", -0.1)
    wait_for(lambda: session.simulation.settings.trail == -0.1)
    press(page, "Reset")  # relaunched with its roll rate
    wait_for_text(page, 'has fallen', 90000)
    set_slider(page, "Trail (m)", 0.04)
    wait_for(lambda: abs(session.simulation.model.benchmark.c - 0.04) < 1e-12)
    result = wait_for(lambda: session.eigen_model is session.simulation.model
                      and session.eigen_result)
    new_weave = f"Weave speed {result.weave_speed:.2f} m/s"
    assert new_weave != "Weave speed 4.29 m/s"
    wait_for_text(page, new_weave, 20000)
    assert "Traceback" not in page_text(page) and "Refused" not in page_text(page)
    press(page, "Reset")
    wait_for(lambda: session.simulation.running and session.simulation.time > 0.3)
    assert session.simulation.plant.model.benchmark.c == pytest.approx(0.04)
    assert abs(session.simulation.plant.roll) < 0.2
    page.close()


@pytest.mark.slow
def test_paused_then_fallen_for_a_minute_the_page_stays_light_and_answers(
        browser, classroom, pages):
    """Paused 60 s, then fallen 60 s: no websocket frame over 50 KiB in either, and the page
    answers a click (Play; Reset) within 1 s after each (issue 13: 25 -> 153 KiB frames and
    a Reset of 20-60 s)."""
    page = open_page(browser, classroom)
    session = newest_session(classroom)
    frames = record_frames(page)
    page.reload()  # the recorder sees the websocket from its start
    page.get_by_text("Trail (m)").first.wait_for(timeout=90_000)
    session = newest_session(classroom)
    press(page, "Pause")
    wait_for(lambda: session.loop.paused)
    start = time.monotonic()
    time.sleep(STILL_SECONDS)
    paused = [size for when, size in frames if when >= start]
    answered = click_answered_within(page, "Play", "Running")
    print(f"paused {STILL_SECONDS:.0f} s: {len(paused)} frames, largest "
          f"{max(paused, default=0)} B; Play answered in {answered:.2f} s")
    assert max(paused, default=0) < FRAME_LIMIT and answered < 1.0
    set_slider(page, "Trail (m)", -0.1)
    wait_for(lambda: session.simulation.settings.trail == -0.1)
    press(page, "Reset")  # relaunched with its roll rate
    wait_for_text(page, 'has fallen', 90000)
    start = time.monotonic()
    time.sleep(STILL_SECONDS)
    fallen = [size for when, size in frames if when >= start]
    set_slider(page, "Trail (m)", 0.08)
    wait_for(lambda: abs(session.simulation.model.benchmark.c - 0.08) < 1e-12)
    answered = click_answered_within(page, "Reset", "Running")
    print(f"fallen {STILL_SECONDS:.0f} s: {len(fallen)} frames, largest "
          f"{max(fallen, default=0)} B; Reset answered in {answered:.2f} s")
    assert max(fallen, default=0) < FRAME_LIMIT and answered < 1.0
    page.close()


@pytest.mark.slow  # about 72 s (a browser sequence): CI runs it, `pytest -m slow`
def test_two_tabs_have_their_own_trail_and_a_closed_tab_frees_its_simulation(
        browser, classroom, pages):
    # Two tabs render WebGL on the CPU (SwiftShader) side by side on two cores: smaller pages,
    # and every action may wait as long as opening a page may.
    first = open_page(browser, classroom, viewport=TWO_TAB_VIEWPORT)
    first.set_default_timeout(OPEN_TIMEOUT_MS)
    first_session = newest_session(classroom)
    second = open_page(browser, classroom, viewport=TWO_TAB_VIEWPORT)
    second.set_default_timeout(OPEN_TIMEOUT_MS)
    second_session = newest_session(classroom)
    assert first_session is not second_session
    set_slider(first, "Trail (m)", 0.05)
    set_slider(second, "Trail (m)", 0.06)
    wait_for(lambda: abs(first_session.simulation.model.benchmark.c - 0.05) < 1e-12
             and abs(second_session.simulation.model.benchmark.c - 0.06) < 1e-12)
    time.sleep(1.0)
    assert first_session.simulation.model.benchmark.c == pytest.approx(0.05)
    weave = [f"Weave speed {s.eigen_result.weave_speed:.2f} m/s" for s in
             wait_for(lambda: [first_session, second_session]
                      if first_session.eigen_model is first_session.simulation.model
                      and second_session.eigen_model is second_session.simulation.model
                      else None)]
    assert weave[0] != weave[1]
    wait_for_text(first, weave[0], 90000)
    wait_for_text(second, weave[1], 90000)
    sessions_before = len(classroom.sessions)
    first.close()
    wait_for(lambda: len(classroom.sessions) == sessions_before - 1 and
             not first_session.loop.alive)
    assert second_session.loop.alive
    second.close()


def test_a_tab_beyond_the_limit_reads_that_the_server_is_full(browser, pages):
    bench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark", course=None,
                                       max_sessions=1)).start()
    occupant = TabClient(bench.url)  # the one session, taken by a websocket tab
    try:
        wait_for(lambda: len(bench.sessions) == 1, timeout=60.0)
        page = browser.new_page(viewport={"width": 500, "height": 400})
        PAGES.append(page)
        page.goto(bench.url)
        wait_for_text(page, 'The server is full', 90_000)
        assert "Trail (m)" not in page_text(page)
    finally:
        occupant.close()
        bench.stop()
