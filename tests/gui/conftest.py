"""Fixtures of the browser tests: one headless Chromium per test module, and the pages a test
opens, closed at its end."""

from __future__ import annotations

import pytest
from chromium import CHROMIUM, CHROMIUM_ARGS, PAGES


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
