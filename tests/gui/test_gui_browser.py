"""The browser workbench end to end, in headless Chromium (Debian ``chromium`` + playwright).

One workbench server in presenter mode (``shared``: one simulation every tab follows; the real
DART plant, benchmark bicycle) for the whole module; each test opens its own page. A
session per tab is tested in ``test_gui_classroom_browser.py``. The launch roll rate is zero here so the bicycle runs upright until the
test pushes it. Recipe from ``../shared/notes/viser.md``: /usr/bin/chromium, --no-sandbox,
SwiftShader, no background networking; wait until "Connecting..." is gone.
"""

from __future__ import annotations

import base64
import math
import os
import re
import time
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import pytest
from chromium import CHROMIUM, CHROMIUM_ARGS, PAGES  # noqa: F401 (also for other files)
from waiting import free_port, wait_for, wait_for_text

from workbench.gui.events import SetValue
from workbench.gui.loop import IDLE_PUBLISH_PERIOD
from workbench.gui.simulation import FREE_RIDE, SELF_STABILITY

playwright_api = pytest.importorskip("playwright.sync_api")

pytestmark = [pytest.mark.browser,
              pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="no /usr/bin/chromium")]

OPEN_TIMEOUT_MS = 90_000
"""How long a page may take to connect and show its panel."""
SCREENSHOT = Path(__file__).resolve().parents[2] / "docs" / "workbench.png"


@pytest.fixture(scope="module")
def workbench():
    """The server for the module. The plant's stderr silencing (a process-wide dup2 of file
    descriptor 2 around every step) is switched off here: from the simulation thread it races
    with pytest's own descriptor capture between tests ("Bad file descriptor")."""
    from contextlib import nullcontext

    import workbench.plant.plant as plant_module
    from workbench.gui.app import Workbench, WorkbenchOptions

    patch = pytest.MonkeyPatch()
    patch.setattr(plant_module, "silenced_stderr", nullcontext)
    bench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark",
                                       launch_roll_rate=0.0, publish_rate=20.0,
                                       shared=True)).start()
    yield bench
    bench.stop()
    patch.undo()


def open_page(browser, workbench, requests: list[str] | None = None, *,
              viewport: tuple[int, int] = (900, 650)):
    """A new page on the workbench, once its panel is up. Small by default: SwiftShader
    renders on the CPU, and the machine is shared: with one tab already rendering, a second
    takes 10-30 s to show its panel on two cores, hence the generous wait."""
    page = browser.new_page(viewport={"width": viewport[0], "height": viewport[1]})
    PAGES.append(page)
    if requests is not None:
        page.on("request", lambda request: requests.append(request.url))
    page.goto(workbench.url)
    page.wait_for_function("() => document.body && document.body.innerText.length > 0 && "
                           "!document.body.innerText.includes('Connecting...')",
                           timeout=OPEN_TIMEOUT_MS, polling=250)
    page.get_by_text("Trail (m)").first.wait_for(timeout=OPEN_TIMEOUT_MS)
    return page


def number_box(page, label: str):
    """The number input beside the slider labelled ``label``: the label's ``for`` is the
    slider's viser id (stable across re-renders), whose row also holds the number input."""
    slider_id = page.evaluate("""label => [...document.querySelectorAll('label')]
        .find(l => l.textContent === label).htmlFor""", label)
    return page.locator(f"[id='{slider_id}']").locator("xpath=..").locator(
        "input.mantine-NumberInput-input")


def set_slider(page, label: str, value: float) -> None:
    box = number_box(page, label)
    box.fill(str(value))
    box.press("Enter")


def assert_still_publishing(workbench, seconds: float = 3.0) -> None:
    """The loop thread is alive and keeps publishing frames (not frozen): a running
    simulation at the publish rate, a still one (fallen, paused) once every
    ``IDLE_PUBLISH_PERIOD`` (issue 13: a still page costs almost nothing, but is not dead)."""
    before = workbench.loop.frames_published
    time.sleep(seconds)
    least = int(seconds / IDLE_PUBLISH_PERIOD) - 1
    assert workbench.loop.alive and workbench.loop.frames_published >= before + least


def capture(page, path: Path) -> None:
    """A PNG of the page through the DevTools protocol (playwright's own screenshot waits
    for web fonts and frames and takes many seconds under SwiftShader)."""
    session = page.context.new_cdp_session(page)
    shot = session.send("Page.captureScreenshot", {"format": "png"})
    path.write_bytes(base64.b64decode(shot["data"]))


def elapsed_time(page) -> float:
    match = re.search(r"Elapsed time\s+([0-9.]+) s", page.evaluate("document.body.innerText"))
    assert match, "no elapsed-time readout on the page"
    return float(match.group(1))


def test_page_loads_only_from_localhost_and_shows_the_controls(browser, workbench, pages):
    requests: list[str] = []
    page = open_page(browser, workbench, requests)
    for label in ("Trail (m)", "Head angle (deg)", "Wind speed (m/s)", "Wind from (deg)",
                  "Power (W)", "Launch speed (m/s)", "Rider mass (kg)", "CdA (m^2)"):
        assert page.get_by_text(label, exact=True).count() >= 1, label
    for button in ("Pause", "Reset", "Push (10 N, 0.1 s)"):
        assert page.get_by_role("button", name=button).count() == 1, button
    page.wait_for_timeout(500)
    hosts = {urlparse(url).hostname for url in requests if urlparse(url).scheme
             not in ("data", "blob")}
    assert requests and hosts == {"127.0.0.1"}
    page.close()


@pytest.mark.slow  # about 29 s (a browser sequence): CI runs it, `pytest -m slow`
def test_scene_holds_one_ellipsoid_per_body(browser, workbench, pages):
    """The page holds the bodies' batched ellipsoid mesh, one instance per body (and the
    wheels' rings and the steer axis as nodes of their own)."""
    page = open_page(browser, workbench)
    names = wait_for(lambda: [n for n in page.evaluate(
        "Object.keys(window.__viserMutable.nodeRefFromName)")
        if n.endswith(("/ellipsoids", "/ring", "/steer_axis"))], timeout=20.0)
    assert sorted(n.split("/")[-1] for n in names) == ["ellipsoids", "ring", "ring",
                                                       "steer_axis"]
    scene = workbench.shared.scene
    assert [body.name for body in scene.bodies] == \
        [body.name for body in workbench.simulation.bodies]
    assert len(scene.ellipsoids.batched_positions) == len(scene.bodies) == 4


@pytest.mark.slow  # about 30 s (a browser sequence): CI runs it, `pytest -m slow`
def test_trail_slider_changes_the_model_and_the_weave_speed_shown(browser, workbench, pages):
    """Benchmark bicycle: weave speed 4.29 m/s at c = 0.08 m (Meijaard 2007 Table 2); less
    trail moves it (the page's eigenvalue plot title shows the new value)."""
    page = open_page(browser, workbench)
    assert "Weave speed 4.29 m/s" in page.evaluate("document.body.innerText")
    set_slider(page, "Trail (m)", 0.04)
    wait_for(lambda: abs(workbench.simulation.model.benchmark.c - 0.04) < 1e-12)
    shared = workbench.shared
    result = wait_for(lambda: shared.eigen_model is workbench.simulation.model
                      and shared.eigen_result)
    new_weave = f"Weave speed {result.weave_speed:.2f} m/s"
    assert new_weave != "Weave speed 4.29 m/s"

    def marked_weave_speed() -> float:
        """The speed under the plot's weave marker (column 5) in the data last sent: the
        sweep's result is stored before the plot, drawn on viser's loop, is sent."""
        sent = shared.eigen_plot.last_sent
        return float(sent[0][np.nanargmin(np.abs(sent[5]))]) if len(sent) > 5 else math.nan

    wait_for(lambda: marked_weave_speed() == pytest.approx(result.weave_speed), timeout=30.0)
    wait_for_text(page, new_weave, 20000)
    set_slider(page, "Trail (m)", 0.08)
    wait_for(lambda: abs(workbench.simulation.model.benchmark.c - 0.08) < 1e-12)
    page.close()


@pytest.mark.slow  # about 23 s (a browser sequence): CI runs it, `pytest -m slow`
def test_push_produces_a_roll_response_in_the_plot_data(browser, workbench, pages):
    """Launched upright with no roll rate, the bicycle runs at zero roll until the page's push
    button gives it 10 N for 0.1 s; the roll series of the plot then moves."""
    page = open_page(browser, workbench)
    page.get_by_role("button", name="Reset").click()
    wait_for(lambda: 0.3 < workbench.simulation.time < 5.0, timeout=20.0)
    quiet = np.abs(workbench.shared.roll_steer.columns()[1]).max()
    page.get_by_role("button", name="Push (10 N, 0.1 s)").click()
    wait_for(lambda: np.abs(workbench.shared.roll_steer.columns()[1]).max() > 0.02, timeout=20.0)
    assert quiet < 1e-3
    sent = np.asarray(workbench.shared.roll_steer.handle.data[1])
    assert np.abs(sent).max() > 0.02
    page.close()


@pytest.mark.slow  # about 49 s (a browser sequence): CI runs it, `pytest -m slow`
def test_two_tabs_both_update_and_closing_one_leaves_the_other(browser, workbench, pages):
    """Both pages' elapsed-time readouts advance; after one closes, the other's still does.
    Polled rather than read after a fixed wait: under SwiftShader on a loaded machine a page
    can take over a second to render the next readout."""
    first, second = open_page(browser, workbench), open_page(browser, workbench)
    assert workbench.simulation.running, workbench.simulation.status
    before = (elapsed_time(first), elapsed_time(second))
    wait_for(lambda: elapsed_time(first) > before[0] and elapsed_time(second) > before[1],
             timeout=15.0)
    first.close()
    later = elapsed_time(second)
    wait_for(lambda: elapsed_time(second) > later, timeout=15.0)
    assert_still_publishing(workbench)
    second.close()


@pytest.mark.slow  # about 45 s (a browser sequence): CI runs it, `pytest -m slow`
def test_extreme_sliders_never_crash_or_freeze_the_server(browser, workbench, pages):
    page = open_page(browser, workbench)
    for label, value in (("Trail (m)", -0.1), ("Head angle (deg)", 60), ("Head angle (deg)", 85),
                         ("Launch speed (m/s)", 0.5)):
        set_slider(page, label, value)
        page.wait_for_timeout(300)
    workbench.events.post(SetValue("wind_speed", 20.0))  # disabled in the page: no aero yet
    page.get_by_role("button", name="Push (10 N, 0.1 s)").click()
    workbench.events.post(SetValue("head_angle_deg", 95.0))  # beyond the slider: refused
    wait_for_text(page, "Refused", 20000)
    page.wait_for_function("document.body.innerText.includes('has fallen') || "
                           "document.body.innerText.includes('has diverged')",
                           timeout=20000, polling=250)
    assert_still_publishing(workbench)
    assert "Press Reset" in page.evaluate("document.body.innerText")
    # Free ride on a rideable bicycle (geometry back to road values, launched at a speed its
    # balance controller rides), so the 20 m/s wind below acts on a running bicycle: with the
    # extreme trail, head angle and 0.5 m/s above it could fall before the wind reached it,
    # and the wind check would depend on that race.
    for name, value in (("trail", 0.08), ("head_angle_deg", 72.0), ("launch_speed", 5.0)):
        workbench.events.post(SetValue(name, value))
    workbench.events.post(SetValue("scenario", FREE_RIDE))  # wind is modelled here
    wait_for(lambda: workbench.simulation.rider is not None)
    set_slider(page, "Wind speed (m/s)", 20)
    # Relaunched in the wind: the free ride may fall (in a 20 m/s crosswind, or before the
    # slider's value arrives), and a fallen bicycle's air load no longer updates.
    wait_for(lambda: workbench.simulation.settings.wind_speed == 20.0)
    page.get_by_role("button", name="Reset").click()

    def in_strong_wind() -> bool:
        rider = workbench.simulation.rider
        return rider is not None and rider.air.apparent_speed > 15.0

    wait_for(in_strong_wind, timeout=20.0)
    assert_still_publishing(workbench)
    workbench.events.post(SetValue("scenario", SELF_STABILITY))
    for label, value in (("Trail (m)", 0.08), ("Head angle (deg)", 72), ("Launch speed (m/s)", 5),
                         ("Wind speed (m/s)", 0)):
        set_slider(page, label, value)
    page.get_by_role("button", name="Reset").click()
    wait_for(lambda: workbench.simulation.running and workbench.simulation.time > 0.2)
    page.close()


@pytest.mark.slow  # about 20 s (a browser sequence): CI runs it, `pytest -m slow`
def test_screenshot_of_the_running_workbench(browser, workbench, pages, tmp_path):
    """A screenshot of the running page. With UPDATE_SCREENSHOT=1 it is the README's
    docs/workbench.png: the default model (road59, bicycle and rider) on its own server."""
    from workbench.gui.app import Workbench, WorkbenchOptions

    update = os.environ.get("UPDATE_SCREENSHOT") == "1"
    bench = Workbench(WorkbenchOptions(port=free_port())).start() if update else workbench
    try:
        viewport = (1400, 900) if update else (900, 650)
        page = open_page(browser, bench, viewport=viewport)
        page.get_by_role("button", name="Push (10 N, 0.1 s)").click()
        close = page.locator(".mantine-Notification-closeButton")
        if update and close.count():
            close.first.click()  # the "software WebGL" notice of headless Chromium
        page.wait_for_timeout(4000)
        target = SCREENSHOT if update else tmp_path / "workbench.png"
        target.parent.mkdir(parents=True, exist_ok=True)
        capture(page, target)
        page.close()
    finally:
        if update:
            bench.stop()
    import matplotlib.image

    pixels = matplotlib.image.imread(str(target))
    assert pixels.shape[:2] == (viewport[1], viewport[0]) and pixels.std() > 0.05
