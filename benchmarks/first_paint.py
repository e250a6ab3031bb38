"""First paint of the browser workbench (issue 13: scene and controls within 3 s of
navigation): where a first tab's time goes, against a bare viser page as the baseline.

Run ``python benchmarks/first_paint.py [--repeats N]`` (headless Chromium at
/usr/bin/chromium with SwiftShader, as the browser tests run it). For each of N fresh pages:

- browser: navigation to the DOM loaded (the client bundle), to "Connecting..." gone (the
  websocket up), to the panel's first control ("Trail (m)") on the page, and to the bicycle's
  first body in the scene (``window.__viserMutable.nodeRefFromName``);
- server: the time the tab's session takes to build on viser's event loop, in its two parts
  (the panel and the bicycle queued; then the plots panel, its tabs, the course and the
  views; the simulation itself is the spare built in advance).

Each repeat opens the workbench twice: as it serves a tab (the panel and the bicycle first,
the plots panel ``sessions.PLOTS_DELAY`` s later) and with the whole page sent in one go
(``plots_delay = None``, as before issue 13's first-paint change), so the two compare under
the same load.

The baseline, measured in the same run, is a bare viser server with one markdown line: the
time until that line shows is the browser's own share (bundle parse, React, WebGL context
under SwiftShader), which no server change can remove. Printed: medians in seconds and the
workbench's panel and scene times as ratios of the baseline.
"""

from __future__ import annotations

import argparse
import socket
import statistics
import time
from contextlib import nullcontext

import viser
from playwright.sync_api import sync_playwright

import workbench.plant.plant as plant_module
from workbench.gui.app import Workbench, WorkbenchOptions
from workbench.gui.sessions import PLOTS_DELAY

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
        "--disable-background-networking", "--disable-component-update", "--no-first-run"]
VIEWPORT = {"width": 900, "height": 650}
TIMEOUT_MS = 120_000
TARGET_S = 3.0


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def open_timed(browser, url: str, text: str, node: str | None) -> dict[str, float]:
    """Seconds from navigation to: DOM loaded, connected, ``text`` shown, scene ``node``."""
    page = browser.new_page(viewport=VIEWPORT)
    start = time.perf_counter()
    page.goto(url, wait_until="domcontentloaded")
    out = {"dom": time.perf_counter() - start}
    page.wait_for_function("() => document.body && document.body.innerText.length > 0 && "
                           "!document.body.innerText.includes('Connecting...')",
                           timeout=TIMEOUT_MS, polling=20)
    out["connected"] = time.perf_counter() - start
    page.get_by_text(text).first.wait_for(timeout=TIMEOUT_MS)
    out["panel"] = time.perf_counter() - start
    if node is not None:
        page.wait_for_function(
            "name => { const m = window.__viserMutable; return m && m.nodeRefFromName && "
            "Object.keys(m.nodeRefFromName).some(k => k.includes(name)); }", arg=node,
            timeout=TIMEOUT_MS, polling=20)
        out["scene"] = time.perf_counter() - start
    page.close()
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    repeats = parser.parse_args().repeats
    plant_module.silenced_stderr = nullcontext  # no descriptor swaps beside a browser
    bare = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    bare.gui.add_markdown("bare viser page")
    bench = Workbench(WorkbenchOptions(port=free_port(), max_sessions=2)).start()
    built: list[float] = []
    rest: list[float] = []
    make_session = bench.sessions.make_session

    def timed_session(client, simulation):
        start = time.perf_counter()
        session = make_session(client, simulation)
        built.append(time.perf_counter() - start)
        build_plots = session.build_plots

        def timed_plots() -> None:
            begin = time.perf_counter()
            build_plots()
            rest.append(time.perf_counter() - begin)

        session.build_plots = timed_plots
        return session

    bench.sessions.make_session = timed_session
    base, work, whole = [], [], []
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            for _ in range(repeats):
                base.append(open_timed(browser, f"http://127.0.0.1:{bare.get_port()}",
                                       "bare viser page", None))
                for rows, delay in ((work, PLOTS_DELAY), (whole, None)):
                    bench.sessions.plots_delay = delay
                    rows.append(open_timed(browser, bench.url, "Trail (m)", "ellipsoid"))
                    opened = len(work) + len(whole)
                    while bench.sessions.freed < opened:  # the closed tab's session freed
                        time.sleep(0.05)
            browser.close()
    finally:
        bench.stop()
        bare.stop()

    def median(rows: list[dict[str, float]], key: str) -> float:
        return statistics.median(row[key] for row in rows)

    print(f"first paint, median of {repeats} fresh pages (s from navigation):")
    print(f"  bare viser page (baseline): DOM {median(base, 'dom'):.2f}, connected "
          f"{median(base, 'connected'):.2f}, text shown {median(base, 'panel'):.2f}")
    for label, rows in (("workbench, panel first:    ", work),
                        ("workbench, page in one go:", whole)):
        print(f"  {label} DOM {median(rows, 'dom'):.2f}, connected "
              f"{median(rows, 'connected'):.2f}, panel {median(rows, 'panel'):.2f}, "
              f"bicycle in the scene {median(rows, 'scene'):.2f}")
    print(f"  server, on the event loop: the panel and bicycle queued in "
          f"{statistics.median(built):.2f}, the plots panel, tabs, course and views in "
          f"{statistics.median(rest):.2f}")
    floor = median(base, "panel")
    print(f"  panel first / in one go: panel {median(work, 'panel') / median(whole, 'panel'):.2f}"
          f", scene {median(work, 'scene') / median(whole, 'scene'):.2f}")
    print(f"  panel / baseline {median(work, 'panel') / floor:.2f}, scene / baseline "
          f"{median(work, 'scene') / floor:.2f}; the browser's own share (the baseline) "
          f"{floor:.2f} s; target {TARGET_S:.0f} s for the scene: "
          f"{'met' if median(work, 'scene') < TARGET_S else 'MISSED'}")


if __name__ == "__main__":
    main()
