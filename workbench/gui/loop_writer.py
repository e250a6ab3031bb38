"""Scene and panel writes run on viser's event-loop thread, whichever thread asks for them.

viser buffers every handle write and wakes its per-client senders with an ``asyncio.Event``;
``Event.set`` is not thread-safe, and a write from another thread while a browser tab connects
can raise ``RuntimeError: deque mutated during iteration`` inside viser and leave that tab's
sender asleep (a tab that never shows its panel). The simulation loop, the eigen worker and
viser's callback pool therefore hand their writes to ``LoopWriter``, which runs them on the
event loop and waits for them (bounded), so writes keep their order and never overlap.

A tab's writer (``for_client``) also drops a write that reaches the event loop after the tab
disconnected: viser closes a tab's buffer before it calls ``on_client_disconnect`` (and awaits
other clean-up in between), so a frame queued meanwhile would land on a closed connection
("Queued a SetPositionMessage on a closed connection").
"""

from __future__ import annotations

import asyncio
import concurrent.futures
from typing import Callable, TypeVar

import viser

T = TypeVar("T")

WRITE_TIMEOUT = 2.0
"""Seconds a writer waits for the event loop before dropping the write (a stalled loop must
not freeze the simulation thread)."""


class LoopWriter:
    """``writer(fn)`` runs ``fn()`` on ``server``'s event loop and returns its result, or
    ``None`` when the loop has stopped or did not get to it within ``timeout`` seconds."""

    def __init__(self, server: viser.ViserServer, *, timeout: float = WRITE_TIMEOUT,
                 client_id: int | None = None) -> None:
        self._server = server
        self._event_loop = server.get_event_loop()
        self.timeout = timeout
        self.client_id = client_id
        self.dropped = 0

    def for_client(self, client: viser.ClientHandle) -> LoopWriter:
        """A writer for one tab: the same event loop and timeout, and a write made after
        ``client`` disconnected is dropped (on the loop, where viser removes the client)."""
        return LoopWriter(self._server, timeout=self.timeout, client_id=client.client_id)

    def _connected(self) -> bool:
        return self.client_id is None or self.client_id in self._server.get_clients()

    def _on_loop_thread(self) -> bool:
        try:
            return asyncio.get_running_loop() is self._event_loop
        except RuntimeError:
            return False

    def __call__(self, write: Callable[[], T]) -> T | None:
        if self._on_loop_thread():
            return write() if self._connected() else None
        result: concurrent.futures.Future[T | None] = concurrent.futures.Future()

        def run() -> None:
            if not result.set_running_or_notify_cancel():
                return
            try:
                result.set_result(write() if self._connected() else None)
            except BaseException as error:  # handed back to the asking thread
                result.set_exception(error)

        try:
            self._event_loop.call_soon_threadsafe(run)
        except RuntimeError:  # the server has stopped
            self.dropped += 1
            return None
        try:
            return result.result(timeout=self.timeout)
        except concurrent.futures.TimeoutError:
            if result.cancel():
                self.dropped += 1
                return None
            return result.result()  # it started meanwhile: let it finish
