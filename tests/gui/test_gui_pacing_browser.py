"""Issue 16 part 4 in headless Chromium: on the Time trial the page offers "Pacing" (constant
power / optimal plan); choosing the plan says "planning...", then the rider rides the plan of
``workbench pace`` (CP 250 W, W' 20 kJ on the 2.5-mile undulating course), the readouts show
the plan's predicted finish beside the point-mass one and the W' balance, and the W' plot
against distance fills.
"""

from __future__ import annotations

from contextlib import nullcontext
from pathlib import Path

import pytest
from test_gui_browser import (
    CHROMIUM,
    free_port,
    open_page,
    wait_for,
)

import workbench.plant.plant as plant_module
from workbench.gui.app import Workbench, WorkbenchOptions
from workbench.gui.pacing_ride import PlanPower
from workbench.gui.simulation import TIME_TRIAL, format_duration

pytestmark = [pytest.mark.browser,
              pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="no /usr/bin/chromium")]

PLAN_TIMEOUT_MS = 120_000


@pytest.fixture(scope="module")
def time_trial():
    """Sessions per tab on the Time trial; the plant's stderr silencing off as in
    ``test_gui_browser`` (its file-descriptor swap fails under pytest's capture)."""
    patch = pytest.MonkeyPatch()
    patch.setattr(plant_module, "silenced_stderr", nullcontext)
    bench = Workbench(WorkbenchOptions(port=free_port(), model="road59", scenario=TIME_TRIAL,
                                       publish_rate=20.0, max_sessions=2)).start()
    yield bench
    bench.stop()
    patch.undo()


def choose(page, label: str, option: str) -> None:
    """Pick ``option`` in the viser dropdown labelled ``label`` (a Mantine Select whose input
    has the id the label's ``for`` names): type into its search box, then click the option
    by dispatching the event (under SwiftShader playwright's "stable" check can time out,
    as ``test_gui_classroom_browser.press`` says)."""
    select_id = page.evaluate("""label => [...document.querySelectorAll('label')]
        .find(l => l.textContent === label).htmlFor""", label)
    box = page.locator(f"[id='{select_id}']")
    box.focus()
    box.fill(option)
    page.get_by_role("option", name=option).dispatch_event("click")


@pytest.mark.slow  # about 43 s (a browser sequence): CI runs it, `pytest -m slow`
def test_choosing_the_optimal_plan_rides_it_and_shows_w_prime(browser, time_trial, pages):
    page = open_page(browser, time_trial, viewport=(900, 700))
    session = wait_for(lambda: time_trial.sessions.session(max(time_trial.sessions.sessions))
                       if time_trial.sessions.sessions else None, timeout=30.0)
    page.get_by_text("Pacing (time trial)").first.wait_for(timeout=PLAN_TIMEOUT_MS)
    page.wait_for_function("document.body.innerText.includes(\"W' balance\")",
                           timeout=PLAN_TIMEOUT_MS, polling=250)
    assert session.simulation.rider.power.power == pytest.approx(200.0)  # the Power slider
    choose(page, "Pacing", "Optimal plan")
    wait_for(lambda: session.simulation.pacing.pacing == "Optimal plan", timeout=30.0)
    simulation = wait_for(lambda: session.simulation if session.simulation.plan is not None
                          else None, timeout=PLAN_TIMEOUT_MS / 1000)
    finish = format_duration(simulation.plan.resimulated_time_s)
    page.wait_for_function(f"document.body.innerText.includes({finish!r})",
                           timeout=PLAN_TIMEOUT_MS, polling=250)
    text = page.evaluate("document.body.innerText")
    assert "Plan's predicted finish" in text and "Predicted finish (point mass)" in text
    assert "optimal plan" in text and "Traceback" not in text
    assert isinstance(simulation.rider.power.power, PlanPower)
    # the W' plot fills as the rider covers distance (a sample every 10 m)
    wait_for(lambda: len(session.wprime_plot.plot.samples) >= 2, timeout=90.0)
    assert session.wprime_plot.plot.sends >= 1
