"""Events from the page to the simulation thread, and the thread-safe queue that carries them.

GUI callbacks run on viser's thread pool; they never touch the plant. They post an event here
and return at once. The simulation thread drains the queue between steps and applies the events
in order. Repeated setting changes of one field (a slider being dragged) coalesce: only the
latest value is kept, so a fast drag cannot pile up plant rebuilds.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any, Union


@dataclass(frozen=True)
class SetValue:
    """Change one setting (``field`` names a ``Settings`` attribute) to ``value``."""

    field: str
    value: Union[float, str, bool]


@dataclass(frozen=True)
class Reset:
    """Restart the current scenario from its initial state with the current settings."""


@dataclass(frozen=True)
class Push:
    """A lateral push on the rear frame: ``force`` newtons (positive to the left) for
    ``duration`` seconds."""

    force: float = 10.0
    duration: float = 0.1


@dataclass(frozen=True)
class SetPaused:
    """Pause (True) or resume (False) the simulation clock."""

    paused: bool


@dataclass(frozen=True)
class SetSpeedFactor:
    """Simulated seconds per wall-clock second (1 is real time, 0.25 slow motion)."""

    factor: float


@dataclass(frozen=True)
class SetModel:
    """Replace the bicycle by ``model`` (a ``Model``, e.g. a lesson's) and launch it, with its
    own trail, head angle and rider mass as the settings (``workbench.gui.model_switch``)."""

    model: Any


Event = Union[SetValue, Reset, Push, SetPaused, SetSpeedFactor, SetModel]


class EventQueue:
    """A thread-safe FIFO of events where a newer ``SetValue`` of a field replaces an older one.

    ``post`` may be called from any thread; ``drain`` (the simulation thread) returns every
    pending event in posting order, with each coalesced setting at the position of its latest
    posting.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._pending: OrderedDict[object, Event] = OrderedDict()
        self._counter = 0
        self._wakeup = threading.Event()

    def post(self, event: Event) -> None:
        """Queue ``event``; a pending ``SetValue`` of the same field is replaced."""
        with self._lock:
            if isinstance(event, SetValue):
                key: object = ("set", event.field)
                self._pending.pop(key, None)
            elif isinstance(event, SetSpeedFactor):
                key = "speed_factor"
                self._pending.pop(key, None)
            else:
                self._counter += 1
                key = ("event", self._counter)
            self._pending[key] = event
        self._wakeup.set()

    def drain(self) -> list[Event]:
        """Remove and return all pending events, oldest first."""
        with self._lock:
            events = list(self._pending.values())
            self._pending.clear()
            self._wakeup.clear()
        return events

    def wait(self, timeout: float) -> bool:
        """Block up to ``timeout`` seconds until an event is posted; True if one is pending."""
        return self._wakeup.wait(timeout)

    def __len__(self) -> int:
        with self._lock:
            return len(self._pending)
