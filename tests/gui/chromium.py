"""The headless Chromium the browser tests drive (Debian ``chromium``, rendering WebGL on the
CPU with SwiftShader), and the list of pages the running test opened."""

from __future__ import annotations

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                 "--disable-background-networking", "--disable-component-update",
                 "--no-first-run"]
PAGES: list = []
"""Pages of the running test (the ``pages`` fixture closes them)."""
