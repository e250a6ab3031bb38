"""What the GUI tests wait with: a free local port for a workbench, and polling a condition."""

from __future__ import annotations

import socket
import time
from collections.abc import Callable
from typing import Any


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def wait_for(condition: Callable[[], Any], timeout: float = 10.0,
             interval: float = 0.05) -> Any:
    """Poll ``condition()`` until it is truthy; return its value or fail after ``timeout``."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(interval)
    raise AssertionError(f"condition not met within {timeout} s")


def wait_for_text(page, text: str, timeout_ms: float = 20_000) -> None:
    """Wait until the page's text includes ``text``, checking every 250 ms: playwright's
    default polls on animation frames, which SwiftShader on a loaded machine fires seconds
    apart (a page showing the text failed a 20 s wait)."""
    page.wait_for_function("text => document.body.innerText.includes(text)", arg=text,
                           timeout=timeout_ms, polling=250)
