"""Issue 14 parts 1-3 in headless Chromium: every lesson opens from the Lessons tab, sets its
scenario, and its first check passes on the measured value and fails on a wrong one; Animate
on the weave at 5 m/s moves the drawn bicycle's roll and steer in the eigenvector's ratio.

One presenter-mode workbench (the real DART plant, the benchmark bicycle, the default course
for the time-trial lesson) and one page for each test; helpers from ``test_gui_browser.py``.
With UPDATE_SCREENSHOT=1 each lesson's page is saved as ``docs/lessons/<lesson>.png``.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numpy as np
import pytest
from test_gui_browser import CHROMIUM, OPEN_TIMEOUT_MS, capture, free_port, open_page, wait_for
from waiting import wait_for_text

from workbench import load_model
from workbench.core.paths import STATIC_DIR
from workbench.gui.app import TITLE
from workbench.gui.events import SetModel
from workbench.gui.lessons_tab import CHOOSE, check_key, lesson_label
from workbench.reduced.mode_poses import roll_steer_of

pytestmark = [pytest.mark.browser, pytest.mark.slow,
              pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="no /usr/bin/chromium")]

LESSON_SHOTS = Path(__file__).resolve().parents[2] / "docs" / "lessons"
WEAVE_STEER_TO_ROLL = 1.2979
"""|steer / roll| of the benchmark's weave at 5 m/s (eigenvector of Meijaard 2007's matrices,
docs/teaching.md)."""


@pytest.fixture(scope="module")
def bench():
    """The stderr silencing of the plant is switched off, as in ``test_gui_browser.py``."""
    from contextlib import nullcontext

    import workbench.plant.plant as plant_module
    from workbench.gui.app import Workbench, WorkbenchOptions

    patch = pytest.MonkeyPatch()
    patch.setattr(plant_module, "silenced_stderr", nullcontext)
    workbench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark",
                                           publish_rate=10.0, shared=True)).start()
    yield workbench
    workbench.stop()
    patch.undo()


def visible(locator):
    """The first visible match (viser renders some inputs twice, one copy hidden)."""
    return locator.locator("visible=true").first


def press(locator) -> None:
    """Click without playwright's "stable" check (two animation frames with the same box),
    which times out under SwiftShader on a loaded machine (as ``test_gui_classroom_browser``
    does it)."""
    locator.dispatch_event("click")


def choose(page, current: str, option: str) -> None:
    """Pick ``option`` in the dropdown now showing ``current`` (real mouse clicks, forced)."""
    visible(page.locator(f"input.mantine-Select-input[value={current!r}]")).click(force=True)
    visible(page.get_by_role("option", name=option, exact=True)).click(force=True)


def answer(page, key: str, unit: str, value: float) -> None:
    box = visible(page.get_by_label(f"Answer {key} ({unit})", exact=True))
    box.fill(f"{value:.4f}")
    box.press("Enter")
    page.wait_for_timeout(300)
    press(visible(page.get_by_role("button", name=f"Check {key}", exact=True)))


def test_each_lesson_opens_sets_its_scenario_and_checks_answers(browser, bench, pages):
    """For every lesson: choosing it in the menu sets the simulation's scenario and shows the
    lesson; its first check says Right for the value the library measures and Not quite for
    one two tolerances away (the verdict text on the page)."""
    update = os.environ.get("UPDATE_SCREENSHOT") == "1"
    page = open_page(browser, bench, viewport=(1100, 760) if update else (900, 650))
    close = page.locator(".mantine-Notification-closeButton")
    if close.count():
        close.first.click(force=True)  # the "software WebGL" notice of headless Chromium
    page.get_by_role("tab", name="Lessons").click(force=True)
    tab = bench.shared.lessons
    current = CHOOSE
    for name, lesson in tab.lessons.items():
        label = lesson_label(lesson)
        choose(page, current, label)
        current = label
        wait_for(lambda: bench.simulation.settings.scenario == lesson.scenario, timeout=60.0)
        wait_for_text(page, lesson.title, 60_000)
        visible(page.locator(f"input.mantine-Select-input[value={lesson.scenario!r}]")
                ).wait_for(timeout=60_000)
        key, check = check_key(lesson, 0), lesson.checks[0]
        measured = tab.measure(key)  # the tyre-plant checks take a while, once
        answer(page, key, check.unit, measured)
        wait_for(lambda: tab.verdicts[key].content.startswith("**Right**"), timeout=60.0)
        wait_for_text(page, 'Right: you said', 60_000)
        if update:
            page.evaluate("""() => [...document.querySelectorAll('p')].filter(p =>
                p.innerText.startsWith('Right: you said') && p.offsetParent)
                .forEach(p => p.scrollIntoView({block: 'center'}))""")
            page.wait_for_timeout(1500)
            LESSON_SHOTS.mkdir(parents=True, exist_ok=True)
            capture(page, LESSON_SHOTS / f"{name}.png")
        answer(page, key, check.unit, measured + 2 * check.tolerance)
        wait_for(lambda: tab.verdicts[key].content.startswith("**Not quite**"), timeout=60.0)
        wait_for_text(page, 'Not quite: you said', 60_000)
    page.close()


DRAWN_ROTATIONS = """() => ['rear_frame', 'front_frame'].map(name => {
    const o = window.__viserMutable.nodeRefFromName['/world/bicycle/' + name];
    return o ? [o.quaternion.w, o.quaternion.x, o.quaternion.y, o.quaternion.z] : null; })"""


def rotation(wxyz) -> np.ndarray:
    w, x, y, z = wxyz
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def test_animate_weave_at_5_mps_moves_roll_and_steer(browser, bench, pages):
    """Clicking Animate (weave, 5 m/s: the menu's defaults) in the page drives the bodies:
    roll and steer read back from the rear and front frames' rotations both move, with
    max|steer| / max|roll| the eigenvector's 1.2979 within 5 %, and the page's own scene
    shows a rolled and steered bicycle that lies on the clip (within 0.5 deg). The trace is
    read from the scene handles viser sends to the page: under SwiftShader on this shared
    machine the page's WebGL rendering stalls after a few frames (measured: 3 animation
    frames in 8 s at load 10), and viser applies scene messages in animation frames, so the
    page's nodes cannot be traced at 30 Hz. Stop resumes the simulation."""
    benchmark = load_model("benchmark")
    bench.events.post(SetModel(benchmark))
    wait_for(lambda: bench.simulation.model.name == benchmark.name
             and bench.simulation.model.benchmark.c == pytest.approx(0.08), timeout=60.0)
    page = open_page(browser, bench, viewport=(700, 500))
    press(visible(page.get_by_role("button", name="Animate", exact=True)))
    modes, scene = bench.shared.modes, bench.shared.scene
    wait_for(lambda: modes.frames_shown > 10, timeout=60.0)
    lam = benchmark.benchmark.lam
    traced = []
    for _ in range(180):  # 3 s: more than one period of the slowed clip (2 s)
        traced.append(roll_steer_of(scene.drawn_rotation("rear_frame"),
                                    scene.drawn_rotation("front_frame"), lam))
        time.sleep(1 / 60)
    traced = np.array(traced)
    assert np.ptp(traced, axis=0).min() > math.radians(5.0)  # both roll and steer move
    roll, steer = np.abs(traced).max(axis=0)
    assert steer / roll == pytest.approx(WEAVE_STEER_TO_ROLL, rel=0.05)
    clip = np.stack([modes.trajectory.roll, modes.trajectory.steer], axis=1)

    def page_shows_the_mode() -> bool:
        rear, front = page.evaluate(DRAWN_ROTATIONS)
        if not (rear and front):
            return False
        drawn = np.array(roll_steer_of(rotation(rear), rotation(front), lam))
        return np.abs(drawn).min() > math.radians(0.5) and \
            np.min(np.hypot(*(clip - drawn).T)) < math.radians(0.5)

    wait_for(page_shows_the_mode, timeout=60.0, interval=0.5)
    wait_for_text(page, '0.711 Hz', 30_000)
    press(visible(page.get_by_role("button", name="Stop", exact=True)))
    wait_for(lambda: not bench.loop.paused and not scene.held, timeout=30.0)
    page.close()


DRAWING_NODE = "/world/bicycle/linear_drawing/rear_frame"


def show_tab(page, tab: str, shown) -> None:
    """Click the plots panel's tab ``tab`` until ``shown()`` (a click while the page is still
    building can be lost), up to 90 s."""
    deadline = time.monotonic() + 90.0
    while not shown():
        assert time.monotonic() < deadline, f"tab {tab} never showed"
        page.get_by_role("tab", name=tab).click(force=True, no_wait_after=True,
                                                timeout=OPEN_TIMEOUT_MS)
        time.sleep(2.0)


def test_title_help_and_the_skates_drawing_in_the_page(browser, bench, pages):
    """The logo's title, laid out by Chromium, ends inside the image (it was cut at
    "workbe"); the Help tab states the capsize speed (6.02 m/s, Meijaard 2007 Table 2); with
    lesson c on, Animate draws the two-mass-skate bicycle in the page's scene
    (``/world/bicycle/linear_drawing``) and says so, and Stop removes it."""
    svg = (STATIC_DIR / "logo.svg").read_text(encoding="utf-8")
    shot = browser.new_page(viewport={"width": 400, "height": 100})
    shot.set_content(f"<body style='margin:0'>{svg}</body>")
    right, width = shot.evaluate("""() => { const t = document.querySelector('text');
        const b = t.getBBox(); return [b.x + b.width,
        document.querySelector('svg').viewBox.baseVal.width]; }""")
    shot.close()
    assert right <= width - 2
    page = open_page(browser, bench, viewport=(700, 500))
    assert page.locator(f"img[alt={TITLE!r}]").count() >= 1
    show_tab(page, "Help", lambda: "Capsize speed, 6.02 m/s" in page.inner_text("body"))
    show_tab(page, "Plots", lambda: visible(
        page.get_by_role("button", name="Animate", exact=True)).is_visible())
    bench.shared.lessons.open("c_what_makes_it_stable")
    wait_for(lambda: bench.shared.linear_model is not None, timeout=30.0)
    press(visible(page.get_by_role("button", name="Animate", exact=True)))
    has_drawing = f"() => !!window.__viserMutable.nodeRefFromName[{DRAWING_NODE!r}]"
    page.wait_for_function(has_drawing, timeout=60_000, polling=250)
    wait_for_text(page, 'on a drawing of it', 30_000)
    press(visible(page.get_by_role("button", name="Stop", exact=True)))
    page.wait_for_function(f"() => !({has_drawing})()", timeout=60_000, polling=250)
    bench.shared.lessons.open("a_self_stability")
    page.close()
