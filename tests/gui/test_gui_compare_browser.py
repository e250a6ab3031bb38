"""Issue 14 parts 4-6 in headless Chromium, a session per tab: pinning a design and moving
the trail shows both eigenvalue curves; a 50 N push shows its arrow; a share link reopens its
settings; the CSV download holds the run's columns; the labels fit on one line.

The physics of the push (the roll it gives against the linear model) and the parsing of links
are checked without a browser in ``test_gui_compare.py``.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from gui_stand_in import LinearStandInPlant
from test_gui_browser import (
    CHROMIUM,
    OPEN_TIMEOUT_MS,
    PAGES,
    free_port,
    set_slider,
    wait_for,
)
from test_gui_classroom_browser import press

from workbench.gui.app import Workbench, WorkbenchOptions
from workbench.gui.run_record import COLUMNS
from workbench.gui.sharing import share_link
from workbench.gui.simulation import Settings

pytestmark = [pytest.mark.browser,
              pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="no /usr/bin/chromium")]

VIEWPORT = (1100, 700)
"""Wide enough for the plots panel (440 px) and the main panel (400 px) side by side."""


@pytest.fixture(scope="module")
def bench():
    """Sessions per tab (links apply on connect), the benchmark bicycle on the linear
    stand-in plant (the page, not the physics, is under test here)."""
    workbench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark", course=None,
                                           launch_roll_rate=0.0, publish_rate=20.0,
                                           max_sessions=2),
                          plant_factory=LinearStandInPlant).start()
    yield workbench
    workbench.stop()


def open_tab(browser, bench, url: str | None = None):
    """A page and its session (the only one: each test closes its page)."""
    wait_for(lambda: len(bench.sessions) == 0, timeout=30.0)
    page = browser.new_page(viewport={"width": VIEWPORT[0], "height": VIEWPORT[1]})
    PAGES.append(page)
    page.goto(url or bench.url)
    page.get_by_text("Trail (m)").first.wait_for(timeout=OPEN_TIMEOUT_MS)
    session = wait_for(lambda: next((s for s in bench.sessions.sessions.values()
                                     if s is not None), None), timeout=30.0)
    return page, session


def show_tab(page, tab: str, probe: str, role: str = "button") -> None:
    """Click the plots panel's tab ``tab`` until the element ``probe`` (a button, or another
    ``role``) in it is visible (a click while the page is still building can be lost)."""
    button = page.get_by_role(role, name=probe)
    deadline = time.monotonic() + 60.0
    while not button.is_visible():
        assert time.monotonic() < deadline, f"tab {tab} never showed {probe}"
        page.get_by_role("tab", name=tab).click(force=True, no_wait_after=True,
                                                timeout=OPEN_TIMEOUT_MS)
        time.sleep(2.0)


def open_folder(page, folder: str, probe: str) -> None:
    """Wait until the button ``probe`` of the (open) folder ``folder`` shows."""
    page.get_by_text(folder, exact=True).first.wait_for(timeout=OPEN_TIMEOUT_MS)
    page.get_by_role("button", name=probe).wait_for(state="visible", timeout=OPEN_TIMEOUT_MS)


def page_text(page) -> str:
    return page.evaluate("document.body.innerText")


@pytest.mark.slow  # about 41 s (a browser sequence): CI runs it, `pytest -m slow`
def test_pin_then_moving_the_trail_shows_both_eigenvalue_curves(browser, bench, pages):
    page, session = open_tab(browser, bench)
    wait_for(lambda: session.eigen_result is not None)
    show_tab(page, "Design", "Pin this design")
    press(page, "Pin this design")
    wait_for(lambda: session.views.pin.pinned is not None, timeout=20.0)
    set_slider(page, "Trail (m)", 0.12)
    wait_for(lambda: "+0.040" in session.views.pin.table.content, timeout=60.0)
    page.wait_for_function("document.body.innerText.includes('+0.040')",
                           timeout=OPEN_TIMEOUT_MS, polling=250)
    show_tab(page, "Plots", "Fixed roll scale", role="checkbox")
    page.wait_for_function("document.body.innerText.includes('pinned weave')",
                           timeout=OPEN_TIMEOUT_MS, polling=250)
    plot = session.eigen_plot
    wait_for(lambda: len(plot.last_sent) == 15 and plot.result is session.eigen_result)
    assert abs(session.eigen_model.benchmark.c - 0.12) < 1e-12
    assert "weave" in page_text(page)
    assert "/world/bicycle/ghost" in page.evaluate(
        "Object.keys(window.__viserMutable.nodeRefFromName)")


ARROW_VISIBLE = """name => new Promise(done => {
    const start = Date.now();
    const poll = () => {
        const node = window.__viserMutable.nodeRefFromName[name];
        if (node && node.visible) return done(true);
        if (Date.now() - start > 60000) return done(false);
        setTimeout(poll, 100);
    };
    poll();
})"""
"""Resolves true once the page's scene node ``name`` is shown (its three.js ``visible``)."""


@pytest.mark.slow  # about 34 s (a browser sequence): CI runs it, `pytest -m slow`
def test_a_50_n_push_shows_its_arrow_while_it_acts(browser, bench, pages):
    """Set 50 N for 2 s on the page, push, pause while the push acts (the arrow must stay
    until the push ends, however slowly the page renders): the page shows the arrow; after
    Play the push ends and the arrow goes."""
    page, session = open_tab(browser, bench)
    for label, value in (("Push size (N)", "50"), ("Push for (s)", "2")):
        box = page.get_by_label(label)
        box.fill(value, timeout=OPEN_TIMEOUT_MS)
        box.press("Enter")
    page.get_by_role("button", name="Push (50 N, 2 s)").wait_for(timeout=30_000)
    press(page, "Push (50 N, 2 s)")
    wait_for(lambda: session.views.push.arrow.visible, timeout=20.0)
    press(page, "Pause")
    wait_for(lambda: session.loop.paused, timeout=20.0)
    assert session.views.push.arrow.visible
    assert page.evaluate(ARROW_VISIBLE, "/world/bicycle/push_arrow")
    press(page, "Play")
    wait_for(lambda: not session.views.push.arrow.visible, timeout=20.0)


def link_value(page) -> str:
    """The value of the "Link" text field (its label is not tied to the input by id)."""
    return page.evaluate("""() => {
        let e = [...document.querySelectorAll('label')].find(l => l.textContent === 'Link');
        while (e && !e.querySelector('input')) e = e.parentElement;
        return e ? e.querySelector('input').value : '';
    }""")


def test_a_share_link_reopens_its_settings_and_shows_itself(browser, bench, pages):
    wanted = Settings(trail=0.11, head_angle_deg=70.0, launch_speed=6.0)
    link = share_link(bench.url, wanted)
    page, session = open_tab(browser, bench, link)
    wait_for(lambda: (session.simulation.settings.trail, session.simulation.settings.head_angle_deg,
                      session.simulation.settings.launch_speed) == (0.11, 70.0, 6.0), timeout=30.0)
    open_folder(page, "Share and export", "Download CSV")
    model = session.views.sharing.model_label()  # the Model menu's entry leads the link
    wait_for(lambda: link_value(page) == share_link(bench.url, session.simulation.settings,
                                                    model), timeout=30.0)
    assert "trail%3D0.11%26" in link_value(page) and f"model%3D{model}%26" in link_value(page)


@pytest.mark.slow  # about 19 s (a browser sequence): CI runs it, `pytest -m slow`
def test_the_csv_download_has_the_runs_columns(browser, bench, pages, tmp_path):
    page, session = open_tab(browser, bench)
    wait_for(lambda: len(session.views.record.rows) > 20, timeout=30.0)
    open_folder(page, "Share and export", "Download CSV")
    with page.expect_download(timeout=30_000) as download:
        press(page, "Download CSV")
    path = tmp_path / "run.csv"
    download.value.save_as(path)
    lines = path.read_text().splitlines()
    assert lines[0].split(",") == list(COLUMNS)
    assert len(lines) > 20


@pytest.mark.slow  # about 17 s (a browser sequence): CI runs it, `pytest -m slow`
def test_the_labels_fit_on_one_line(browser, bench, pages):
    """"Slow motion (x0.25)" and "Wind speed (m/s)" used to wrap mid-unit."""
    page, _ = open_tab(browser, bench)
    time.sleep(1.0)
    for label in ("Slow motion (x0.25)", "Wind speed (m/s)", "Launch speed (m/s)",
                  "Fixed roll scale", "Push size (N)", "Wind from (deg)", "Rider mass (kg)"):
        lines = page.evaluate("""label => {
            const el = [...document.querySelectorAll('label')]
                .find(e => e.textContent.trim() === label);
            if (!el) return -1;
            const style = getComputedStyle(el.parentElement);
            return el.getBoundingClientRect().height / parseFloat(style.lineHeight);
        }""", label)
        assert 0 < lines < 1.5, (label, lines)


@pytest.mark.slow  # about 37 s (a browser sequence): CI runs it, `pytest -m slow`
def test_the_screenshot_button_downloads_a_png_of_the_view(browser, bench, pages, tmp_path):
    page, _ = open_tab(browser, bench)
    open_folder(page, "Share and export", "Screenshot")
    with page.expect_download(timeout=90_000) as download:
        press(page, "Screenshot")
    path = tmp_path / "view.png"
    download.value.save_as(path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
