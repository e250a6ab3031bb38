"""The eigenvalue sweep, recomputed off the simulation thread after a geometry change.

``workbench.eigen`` over a speed grid takes about a millisecond, but it must never hold up the
simulation or a browser callback, so a small worker thread computes it. Requests coalesce:
only the newest model is computed, and ``on_result`` receives the result (or the ModelError
message) on the worker thread.

A compute that runs elsewhere (the tyre sweep, in a shared worker process) returns a
``concurrent.futures.Future``; the worker waits for it in short slices and gives it up (cancels
it if it has not started) when the worker stops, and cancels a queued one a newer request
replaces, so a closed tab's worker ends at once instead of waiting behind every tab's sweeps.
"""

from __future__ import annotations

import concurrent.futures
import threading
from typing import Any, Callable

import numpy as np
from numpy.typing import NDArray

from ..core.errors import ModelError
from ..model.files import Model
from ..reduced.model_eigen import eigen
from ..reduced.whipple import EigenResult

EIGEN_SPEEDS: NDArray[np.float64] = np.linspace(0.0, 10.0, 201)
"""Speeds (m/s) of the eigenvalue plot: 0 to 10 m/s as in Meijaard 2007 Fig. 3."""


def knife_edge_sweep(model: Model) -> EigenResult:
    """The rolling (knife-edge) model's eigenvalues over ``EIGEN_SPEEDS`` (Meijaard 2007)."""
    return eigen(model, EIGEN_SPEEDS)


SUPERSEDED = object()
"""What ``EigenWorker._wait_for`` returns for a future given up (stop, or a newer request)."""

WAIT_SLICE = 0.1
"""Seconds between the worker's checks for a stop or a newer request while a future runs."""


class EigenWorker:
    """Computes ``compute(model, *inputs)`` (by default ``knife_edge_sweep(model)``) for the
    newest submitted model (and its inputs) on its thread."""

    def __init__(self, on_result: Callable[[Model, Any], None],
                 on_error: Callable[[str], None] = lambda message: None, *,
                 compute: Callable[..., Any] = knife_edge_sweep) -> None:
        self.on_result = on_result
        self.on_error = on_error
        self.compute = compute
        self._lock = threading.Lock()
        self._wanted: tuple[Model, tuple[Any, ...]] | None = None
        self._wakeup = threading.Event()
        self._stop = False
        self._thread = threading.Thread(target=self._run, name="eigen-worker", daemon=True)
        self._thread.start()

    def submit(self, model: Model, *inputs: Any) -> None:
        """Ask for the sweep of ``model`` (with ``inputs``, passed on to ``compute``); a
        pending older request is dropped."""
        with self._lock:
            self._wanted = (model, inputs)
        self._wakeup.set()

    def stop(self) -> None:
        """Finish the worker thread."""
        self._stop = True
        self._wakeup.set()
        self._thread.join(5.0)

    @property
    def alive(self) -> bool:
        """True while the worker thread runs."""
        return self._thread.is_alive()

    def _wait_for(self, future: concurrent.futures.Future[Any]) -> Any:
        """``future``'s result, or ``SUPERSEDED``: at once when the worker is stopped (the
        future cancelled if it has not started), or when a newer request is waiting and the
        future had not started (cancelled). A running one is waited for and delivered, so
        requests coming faster than a sweep takes never starve the plot of results."""
        while True:
            try:
                return future.result(timeout=WAIT_SLICE)
            except concurrent.futures.TimeoutError:
                with self._lock:
                    stopped, newer = self._stop, self._wanted is not None
                if stopped:
                    future.cancel()
                    return SUPERSEDED
                if newer and future.cancel():
                    return SUPERSEDED

    def _run(self) -> None:
        while True:
            self._wakeup.wait()
            with self._lock:
                wanted, self._wanted = self._wanted, None
                self._wakeup.clear()
            if self._stop:
                return
            if wanted is None:
                continue
            model, inputs = wanted
            try:
                result = self.compute(model, *inputs)
                if isinstance(result, concurrent.futures.Future):
                    result = self._wait_for(result)
                    if result is SUPERSEDED:
                        continue
            except ModelError as error:
                self.on_error(str(error))
                continue
            except Exception as error:  # keep the worker alive for the next geometry
                self.on_error(f"eigenvalues failed: {type(error).__name__}: {error}")
                continue
            self.on_result(model, result)
