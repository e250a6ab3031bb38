"""The eigen worker gives up a compute that runs elsewhere when its tab closes or a newer
request arrives (issue 13's soak: every tab's tyre sweeps share one worker process, about
2 s each; a closed tab's worker waited behind all of them, its thread alive and its whole
session with it, 1-2 MB a tab that never came back)."""

from __future__ import annotations

import concurrent.futures
import threading
import time

from workbench.gui.eigen_worker import EigenWorker


class SlowPool:
    """One worker thread standing in for the sweep process: each job waits for ``release``."""

    def __init__(self) -> None:
        self.pool = concurrent.futures.ThreadPoolExecutor(1)
        self.release = threading.Event()
        self.started: list[str] = []

    def job(self, name: str) -> str:
        self.started.append(name)
        self.release.wait(10.0)
        return f"result of {name}"

    def compute(self, model, *inputs) -> concurrent.futures.Future:
        return self.pool.submit(self.job, model)


def test_a_stopped_worker_ends_at_once_and_cancels_its_queued_sweep():
    slow = SlowPool()
    blocker = slow.pool.submit(slow.job, "another tab's sweep")  # the process is busy
    results: list[tuple[object, object]] = []
    worker = EigenWorker(lambda model, result: results.append((model, result)),
                         compute=slow.compute)
    worker.submit("this tab's model")
    time.sleep(0.3)  # its sweep is queued behind the other tab's
    started = time.monotonic()
    worker.stop()
    assert time.monotonic() - started < 1.0  # not the 5 s join, not the other tab's 10 s
    assert not worker.alive
    slow.release.set()
    assert blocker.result(2.0) == "result of another tab's sweep"
    slow.pool.shutdown(wait=True)
    assert slow.started == ["another tab's sweep"]  # this tab's sweep was cancelled
    assert results == []


def test_a_newer_request_cancels_a_queued_sweep_and_a_running_one_is_delivered():
    """A sweep still queued when the slider moves on is cancelled (only the newest runs); one
    already running is delivered, then the newest: requests faster than a sweep never starve
    the plot (a user scenario's sweep never arrived when every newer request gave the
    running one up)."""
    slow = SlowPool()
    blocker = slow.pool.submit(slow.job, "another tab's sweep")
    results: list[tuple[object, object]] = []
    done = threading.Event()

    def on_result(model, result):
        results.append((model, result))
        if model == "trail 0.07":
            done.set()

    worker = EigenWorker(on_result, compute=slow.compute)
    worker.submit("trail 0.05")
    time.sleep(0.3)  # queued behind the other tab's sweep
    worker.submit("trail 0.06")  # the slider moved on: the queued 0.05 is cancelled
    time.sleep(0.3)
    slow.release.set()  # the other tab's sweep ends; 0.06 runs at once (release stays set)
    blocker.result(2.0)
    slow.release.clear()
    deadline = time.monotonic() + 2.0
    while "trail 0.06" not in slow.started and time.monotonic() < deadline:
        time.sleep(0.01)
    worker.submit("trail 0.07")  # while 0.06 runs: it is delivered, then 0.07
    time.sleep(0.3)
    slow.release.set()
    assert done.wait(5.0)
    worker.stop()
    slow.pool.shutdown(wait=True)
    assert "trail 0.05" not in slow.started
    assert results == [("trail 0.06", "result of trail 0.06"),
                       ("trail 0.07", "result of trail 0.07")]


def test_a_plain_compute_is_delivered_as_before():
    results: list[tuple[object, object]] = []
    done = threading.Event()
    worker = EigenWorker(lambda m, r: (results.append((m, r)), done.set()),
                         compute=lambda model: model * 2)
    worker.submit(21)
    assert done.wait(5.0)
    worker.stop()
    assert results == [(21, 42)]
