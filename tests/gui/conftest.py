"""Fixtures of the GUI tests: one headless Chromium per test module, the pages a test opens
(closed at its end), and a presenter-mode workbench on the linear stand-in plant."""

from __future__ import annotations

import pytest
from chromium import CHROMIUM, CHROMIUM_ARGS, PAGES
from gui_stand_in import LinearStandInPlant
from waiting import free_port

from workbench.gui.app import Workbench, WorkbenchOptions


@pytest.fixture(scope="module")
def browser():
    playwright_api = pytest.importorskip("playwright.sync_api")
    with playwright_api.sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield chromium
        chromium.close()


@pytest.fixture
def pages(browser):
    """Pages opened by a test, closed at its end even when it fails (an open page keeps
    rendering in SwiftShader and starves the next test)."""
    PAGES.clear()
    yield PAGES
    for page in PAGES:
        if not page.is_closed():
            page.close()
    PAGES.clear()


@pytest.fixture
def presenter():
    """One shared session (presenter mode) on the benchmark, on the linear stand-in plant:
    fast."""
    bench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark", course=None,
                                       launch_roll_rate=0.0, publish_rate=20.0, shared=True),
                      plant_factory=LinearStandInPlant).start()
    yield bench
    bench.stop()
