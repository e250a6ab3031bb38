"""Bounded plot buffers and capped force arrows (issue 13 parts 2 and 4), without a browser."""

from __future__ import annotations

import socket

import numpy as np
import pytest
import viser

from workbench.gui.plots import MAX_SAMPLES, TimeSeriesPlot
from workbench.gui.scene import FORCE_SCALE, MAX_FORCE_ARROW, force_arrows


@pytest.fixture(scope="module")
def gui():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    server = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
    yield server.gui
    server.stop()


def test_time_standing_still_adds_no_sample_and_sends_nothing(gui):
    """Issue 13: paused, the old buffer took a sample per frame at one time and never
    trimmed (frames grew 25 -> 153 KiB). Now a repeated time is not stored and not sent."""
    plot = TimeSeriesPlot(gui, "t", ("a",))
    assert plot.append(1.0, (0.5,)) and plot.append(1.1, (0.6,))
    plot.flush()
    sends = plot.sends
    for _ in range(1000):
        assert not plot.append(1.1, (0.6,))
        plot.flush()
    assert len(plot.samples) == 2 and plot.sends == sends


def test_the_ring_buffer_never_exceeds_its_length(gui):
    """10 s window at 1 kHz would be 10 000 samples: the ring keeps the last MAX_SAMPLES."""
    plot = TimeSeriesPlot(gui, "t", ("a",))
    for k in range(5000):
        plot.append(k * 0.001, (float(k),))
    assert len(plot.samples) == MAX_SAMPLES
    assert plot.samples[-1][0] == pytest.approx(4.999)
    plot.append(0.0, (0.0,))  # a reset starts a new window
    assert len(plot.samples) == 1


def test_distance_samples_keep_their_spacing(gui):
    """The course plot samples every 10 m: 4 km is 400 samples, not one per frame."""
    plot = TimeSeriesPlot(gui, "d", ("v",), window=1e6, min_step=10.0, max_samples=1000)
    for d in np.arange(0.0, 4000.0, 0.2):
        plot.append(d, (1.0,))
    assert 395 <= len(plot.samples) <= 400


def test_force_arrows_are_scaled_and_capped():
    """A 100 N force is 0.25 m (1/400 m per N); a 10 kN force at a fall is capped at
    MAX_FORCE_ARROW in its own direction; NaN is drawn as nothing."""
    arrows = force_arrows(np.array([[0.0, 100.0, 0.0], [0.0, 0.0, 1e4], [np.nan, 0.0, 0.0]]))
    assert arrows[0] == pytest.approx([0.0, 100.0 * FORCE_SCALE, 0.0])
    assert arrows[1] == pytest.approx([0.0, 0.0, MAX_FORCE_ARROW])
    assert arrows[2] == pytest.approx([0.0, 0.0, 0.0])
