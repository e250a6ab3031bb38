"""The browser workbench streaming each scenario to one and to four tabs.

Starts the workbench (a session per tab) on the bicycle-and-rider model (``models/road59.toml``:
30 rigid bodies, the 14-segment rider included), connects websocket clients that viser takes
for browser tabs (each sends the first camera message, then receives the stream), and
measures over a window, per scenario and per number of tabs (1 and 4):

- the simulation rate of each session (simulated seconds per wall second; 1.0 is real time),
- the frame rate each session published (target >= 30 Hz),
- the bytes per second each client received,
- with one tab, the time from a trail change to its eigenvalue sweep (target 100 ms),
- stutter: the gaps between the messages each tab received (median, 95th percentile and
  longest, ms; at 30 Hz an even stream has 33 ms gaps), and how evenly simulated time
  advanced, sampled every 0.1 s (coefficient of variation of the advance; 0 is even, a
  simulation that stalls and catches up shows as a large one).

Baseline measured in the same run: the plant stepping alone at full speed, so the ratios say
how much of the machine the workbench leaves unused at real time. ``--one-core`` pins the
process to one CPU (the issue's "real time on one core").

    python benchmarks/gui_stream.py [--model road59] [--seconds 10] [--tabs 1 4] [--one-core]
"""

from __future__ import annotations

import argparse
import math
import os
import socket
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import msgspec.msgpack  # noqa: E402
import viser  # noqa: E402
from websockets.sync.client import connect  # noqa: E402

from workbench import load_model  # noqa: E402
from workbench.gui.app import Workbench, WorkbenchOptions  # noqa: E402
from workbench.gui.session import Session  # noqa: E402
from workbench.gui.simulation import SCENARIOS  # noqa: E402
from workbench.plant import build_plant  # noqa: E402


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def plant_alone(model_name: str, seconds: float = 2.0) -> float:
    """Simulated seconds per wall second of the bare plant (fast stepper, 1 ms)."""
    plant = build_plant(load_model(model_name), dt=0.001)
    plant.reset(speed=5.0, roll_rate=0.5)
    start = time.perf_counter()
    plant.step(int(seconds / plant.dt))
    return plant.time / (time.perf_counter() - start)


CAMERA = {"type": "ViewerCameraMessage", "wxyz": (1.0, 0.0, 0.0, 0.0),
          "position": (1.2, -3.2, 1.6), "fov": 1.0, "near": 0.01, "far": 100.0,
          "image_height": 480, "image_width": 640, "look_at": (0.6, 0.0, 0.6),
          "up_direction": (0.0, 0.0, 1.0)}
"""The first camera message: viser counts a client as connected once it arrives."""


class StreamClient:
    """Receives the workbench's websocket stream as a tab would and counts the bytes."""

    def __init__(self, url: str) -> None:
        self.messages = 0
        self.bytes = 0
        self.arrivals: list[float] = []
        self._stop = threading.Event()
        self._socket = connect(url, subprotocols=[f"viser-v{viser.__version__}"],
                               max_size=None)
        self._socket.send(msgspec.msgpack.encode(CAMERA))
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                data = self._socket.recv(timeout=0.5)
            except TimeoutError:
                continue
            except Exception:
                return
            self.messages += 1
            self.bytes += len(data)
            self.arrivals.append(time.perf_counter())

    def close(self) -> None:
        self._stop.set()
        self._socket.close()
        self._thread.join(2.0)


def eigen_latencies(session: Session, changes: int = 10) -> list[float]:
    """Milliseconds from posting a trail change to the new model's eigenvalue sweep being
    ready for the plot (geometry adjusted on the simulation thread, sweep on the worker)."""
    from workbench.gui.events import SetValue

    latencies = []
    for k in range(changes):
        trail = 0.03 + 0.005 * k
        start = time.perf_counter()
        session.events.post(SetValue("trail", trail))
        while session.eigen_model is None or abs(session.eigen_model.benchmark.c - trail) > 1e-9:
            time.sleep(0.0005)
        latencies.append((time.perf_counter() - start) * 1e3)
        time.sleep(0.2)
    return latencies


def gaps_ms(arrivals: list[float], start: float, end: float) -> list[float]:
    """Milliseconds between the messages that arrived in [start, end]."""
    times = [t for t in arrivals if start <= t <= end]
    return [1e3 * (b - a) for a, b in zip(times, times[1:])]


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))] if ordered else math.nan


def evenness(advances: list[float]) -> float:
    """Coefficient of variation of the simulated time advanced per sampling interval."""
    if len(advances) < 2:
        return math.nan
    mean = sum(advances) / len(advances)
    spread = math.sqrt(sum((a - mean) ** 2 for a in advances) / (len(advances) - 1))
    return spread / mean if mean > 0 else math.inf


def measure(model: str, scenario: str, tabs: int, seconds: float, publish_rate: float,
            latencies: bool) -> tuple[list[float], list[float], list[float], list[float],
                                      list[float], list[float]]:
    """Per session: simulation rates, frame rates, kB/s received, eigen latencies (ms,
    first session, when asked), the message gaps of every tab (ms) and each session's
    unevenness of simulated time (``evenness``)."""
    bench = Workbench(WorkbenchOptions(port=free_port(), model=model, scenario=scenario,
                                       publish_rate=publish_rate, max_sessions=tabs)).start()
    clients = [StreamClient(bench.url.replace("http://", "ws://")) for _ in range(tabs)]
    try:
        deadline = time.monotonic() + 120.0
        while (len(bench.sessions) < tabs or not all(bench.sessions.sessions.values())) and \
                time.monotonic() < deadline:
            time.sleep(0.1)
        sessions = [s for s in bench.sessions.sessions.values() if s is not None]
        time.sleep(2.0)  # initial scene, settle
        sims = [s.simulation.time for s in sessions]
        frames = [s.loop.frames_published for s in sessions]
        received = [c.bytes for c in clients]
        start = time.perf_counter()
        samples = [[s.simulation.time] for s in sessions]
        while time.perf_counter() - start < seconds:
            time.sleep(0.1)
            for series, s in zip(samples, sessions):
                series.append(s.simulation.time)
        wall = time.perf_counter() - start
        gaps = [g for c in clients for g in gaps_ms(c.arrivals, start, start + wall)]
        uneven = [evenness([b - a for a, b in zip(series, series[1:])]) for series in samples]
        sim_rates = [(s.simulation.time - t) / wall for s, t in zip(sessions, sims)]
        frame_rates = [(s.loop.frames_published - f) / wall for s, f in zip(sessions, frames)]
        kbytes = [(c.bytes - b) / wall / 1024 for c, b in zip(clients, received)]
        statuses = {s.simulation.status for s in sessions}
        eigen = eigen_latencies(sessions[0]) if latencies and sessions else []
    finally:
        for client in clients:
            client.close()
        bench.stop()
    if statuses != {"running"}:
        print(f"  (statuses during the window: {sorted(statuses)})")
    return sim_rates, frame_rates, kbytes, eigen, gaps, uneven


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="road59")
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--publish-rate", type=float, default=30.0)
    parser.add_argument("--tabs", type=int, nargs="+", default=[1, 4])
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS))
    parser.add_argument("--one-core", action="store_true")
    args = parser.parse_args()
    if args.one_core and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    cores = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else "?"
    print(f"cores: {cores}")

    baseline = plant_alone(args.model)
    print(f"baseline: plant alone steps {baseline:.1f} x real time ({args.model}, rolling)")
    worst = math.inf
    for scenario in args.scenarios:
        for tabs in args.tabs:
            sim, fps, kbs, eigen, gaps, uneven = measure(
                args.model, scenario, tabs, args.seconds, args.publish_rate,
                latencies=tabs == 1)
            worst = min(worst, min(sim, default=0.0))
            print(f"{scenario:15s} {tabs} tab(s): simulated / wall "
                  f"{' '.join(f'{r:.2f}' for r in sim)}; frames/s "
                  f"{' '.join(f'{r:.0f}' for r in fps)}; kB/s per tab "
                  f"{' '.join(f'{r:.0f}' for r in kbs)}; ratio to the bare plant "
                  f"{min(sim, default=0.0) / baseline:.3f}")
            print(f"  stutter: message gaps median {percentile(gaps, 0.5):.0f} ms, 95 % "
                  f"{percentile(gaps, 0.95):.0f} ms, longest {max(gaps, default=math.nan):.0f}"
                  f" ms; simulated time per 0.1 s, coefficient of variation "
                  f"{' '.join(f'{u:.2f}' for u in uneven)}")
            if eigen:
                print(f"  eigenvalue plot after a trail change: median "
                      f"{sorted(eigen)[len(eigen) // 2]:.0f} ms, max {max(eigen):.0f} ms "
                      "(target 100 ms)")
    return 0 if worst > 0.95 else 1


if __name__ == "__main__":
    sys.exit(main())
