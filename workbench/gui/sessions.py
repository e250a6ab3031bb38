"""A session per visitor: each browser tab gets its own simulation, created when it connects
and freed when it disconnects, up to ``max_sessions`` at once; or, in presenter mode, one
shared session that every tab follows.

viser calls ``on_client_connect`` for every new tab (a reload is a new client). The callbacks
here are ``async``, so they run on viser's event loop, where the session's panel and scene are
built (a write from another thread while a tab connects can stall that tab, see
``workbench.gui.loop_writer``); the simulation itself (plant build, the balance controller's
Riccati solves) is made on a worker thread meanwhile, so the event loop, and every other tab,
never waits on physics. One simulation is kept built in advance, so that the first tab's
bicycle arrives without waiting for a plant build. A tab beyond the limit waits
``FULL_GRACE`` seconds for a place (a tab closed just before may not be disconnected yet),
then gets one line saying the server is full.

First paint: a tab's panel and bicycle are sent first and the rest of its page (the plots
panel with its hidden tabs, the course, the views) ``PLOTS_DELAY`` seconds later, so that
the browser draws the controls without laying out seven plots first
(``benchmarks/first_paint.py`` measures both ways).

A closed tab's session is collected (its panel callbacks hold it in reference cycles) and
the C allocator is asked to hand the freed pages back (``release_freed_memory``): without
that, glibc keeps most of a closed session's freed memory inside the process, and 20 tabs
opened and closed grew resident memory by 8-27 MB although nothing leaked (``malloc_trim``
brought it back to within 1 MB, one malloc arena instead of one per thread did not).
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import ctypes
import ctypes.util
import gc
import os
import threading
import time
from typing import Callable

import viser

from .session import Session
from .simulation import Simulation

FULL_MESSAGE = ("### The server is full\n\nThis workbench already runs {limit} simulations, "
                "its limit (`--max-sessions`). Close another tab, or try again in a while.")
"""What a tab beyond the limit shows (``{limit}`` is the limit)."""


FULL_GRACE = 3.0
"""Seconds a tab that finds the server full waits for a place before it is refused: a visitor
who closes a tab and opens another (a reload) arrives before the server has handled the
closed tab's disconnect, and must not be told the server is full."""

PLOTS_DELAY = 0.5
"""Seconds between sending a tab's panel and bicycle and building the rest of its page."""


def _malloc_trim() -> Callable[[int], int] | None:
    """glibc's ``malloc_trim`` (None where the C library has none: macOS, musl, Windows)."""
    name = ctypes.util.find_library("c")
    try:
        return ctypes.CDLL(name).malloc_trim if name else None
    except (OSError, AttributeError):
        return None


MALLOC_TRIM = _malloc_trim()


_startup_frozen = threading.Event()


def freeze_startup_objects() -> None:
    """Once per process, after the first simulation is built (the imports, numba's kernel,
    the model and the server all alive): collect, then move every object into the
    collector's permanent generation (``gc.freeze``), so that a full collection (ours at a
    tab's close, or Python's own) scans only what came later: 0.88 s before, under 1 ms after,
    on this loaded machine. Objects alive now that later die only in reference cycles are
    never collected; once per process that is at most one workbench's."""
    if not _startup_frozen.is_set():
        _startup_frozen.set()
        gc.collect()
        gc.freeze()


def release_freed_memory() -> None:
    """Collect the garbage in reference cycles (a closed session's), then return the C
    allocator's free pages to the system (glibc ``malloc_trim(0)``; nothing more where there
    is none). A full collection holds the interpreter lock: 0.4-0.9 s on a loaded 2-core
    machine unless ``freeze_startup_objects`` ran (trimming alone about 1 ms, but it left
    +11.5 MB: the session was still uncollected)."""
    gc.collect()
    if MALLOC_TRIM is not None:
        MALLOC_TRIM(0)


def default_max_sessions() -> int:
    """Concurrent simulations by default: two per core (a tyre scenario needs about half a
    core at real time once the plant is fast), at least two."""
    return max(2, 2 * (os.cpu_count() or 1))


class SessionManager:
    """Sessions by viser client id (see the module docstring). ``make_simulation()`` builds a
    fresh ``Simulation``; ``make_session(target, simulation)`` wraps it in a ``Session`` (not
    started; its plots built here if it deferred them). ``plots_delay``: seconds between a
    tab's panel and the rest of its page (None: no wait, the page in one go)."""

    def __init__(self, server: viser.ViserServer, make_simulation: Callable[[], Simulation],
                 make_session: Callable[[viser.ClientHandle, Simulation], Session], *,
                 max_sessions: int) -> None:
        self.server = server
        self.make_simulation = make_simulation
        self.make_session = make_session
        self.max_sessions = max_sessions
        self.sessions: dict[int, Session] = {}
        self.refused: set[int] = set()
        self.freed = 0
        self.plots_delay: float | None = PLOTS_DELAY
        self._lock = threading.Lock()
        self._builder = concurrent.futures.ThreadPoolExecutor(1, "session-builder")
        self._spare: concurrent.futures.Future[Simulation] = self._builder.submit(
            self._first_simulation)
        server.on_client_connect(self._connect)
        server.on_client_disconnect(self._disconnect)

    def __len__(self) -> int:
        with self._lock:
            return len(self.sessions)

    def session(self, client_id: int) -> Session | None:
        """The session of a connected tab, None if it has none (yet, or it was refused)."""
        with self._lock:
            return self.sessions.get(client_id)

    def _first_simulation(self) -> Simulation:
        simulation = self.make_simulation()
        freeze_startup_objects()
        return simulation

    def _take_simulation(self) -> concurrent.futures.Future[Simulation]:
        """The simulation built in advance, and a new one ordered for the next tab."""
        with self._lock:
            spare = self._spare
            self._spare = self._builder.submit(self.make_simulation)
        return spare

    def _reserve(self, client_id: int) -> bool:
        """Reserve a place for ``client_id``'s session; False when the server is full."""
        with self._lock:
            if len(self.sessions) >= self.max_sessions:
                return False
            self.sessions[client_id] = None  # type: ignore[assignment]  # reserved
            return True

    async def _connect(self, client: viser.ClientHandle) -> None:
        deadline = time.monotonic() + FULL_GRACE
        while not (reserved := self._reserve(client.client_id)) and \
                time.monotonic() < deadline:
            await asyncio.sleep(0.05)  # a tab closed just now may not be disconnected yet
        full = not reserved
        if full:
            with self._lock:
                self.refused.add(client.client_id)
            if client.client_id in self.server.get_clients():  # not closed while it waited
                client.gui.add_markdown(FULL_MESSAGE.format(limit=self.max_sessions))
            return
        try:
            simulation = await asyncio.wrap_future(self._take_simulation())
        except Exception as error:  # a model the plant refuses: say so on the page
            with self._lock:
                self.sessions.pop(client.client_id, None)
            client.gui.add_markdown(f"### The simulation could not start\n\n{error}")
            return
        with self._lock:
            gone = client.client_id not in self.sessions  # closed while its simulation came
        if gone:
            return
        session = self.make_session(client, simulation)
        if not session.built:
            if self.plots_delay is not None:
                await asyncio.sleep(self.plots_delay)  # the panel and bicycle go out first
            if client.client_id in self.sessions:
                session.build_plots()
        with self._lock:
            gone = client.client_id not in self.sessions  # closed while it was being built
            if not gone:
                self.sessions[client.client_id] = session
        if gone:
            await asyncio.to_thread(session.stop)
            return
        session.start()

    async def _disconnect(self, client: viser.ClientHandle) -> None:
        with self._lock:
            session = self.sessions.pop(client.client_id, None)
            self.refused.discard(client.client_id)
        if session is not None:
            session.closing = True  # on the event loop: no draw after this one
            await asyncio.to_thread(session.stop)  # joins its threads: off the event loop
            del session
            await asyncio.to_thread(release_freed_memory)
            with self._lock:
                self.freed += 1

    def load_note(self) -> str:
        """``"N sessions on C cores"``: what shares the machine, for the status line."""
        return f"{len(self)} sessions on {os.cpu_count() or 1} cores"

    def stop(self) -> None:
        """Stop every session and the builder."""
        with self._lock:
            sessions = [s for s in self.sessions.values() if s is not None]
            self.sessions.clear()
        for session in sessions:
            session.stop()
        self._builder.shutdown(wait=True, cancel_futures=True)
