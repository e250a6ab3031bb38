"""A closed tab is not written to (issue 13: "no traceback, nothing lost" also means nothing
queued for a tab that is gone). viser closes a tab's message buffer before it calls the
workbench's ``on_client_disconnect``, and awaits other clean-up in between; a frame drawn in
that gap was queued on the closed connection and viser warned "Queued a SetPositionMessage
on a closed connection" (the ten-tab test logged it). A tab's ``LoopWriter.for_client``
drops writes once viser has removed the client."""

from __future__ import annotations

import warnings

from gui_stand_in import LinearStandInPlant
from tab_client import TabClient
from waiting import free_port, wait_for

from workbench.gui.app import Workbench, WorkbenchOptions

TABS = 10


def test_ten_tabs_closing_queue_nothing_on_a_closed_connection():
    """Ten streaming tabs, their simulations publishing at 30 Hz: five closed one after
    another (each session freed), five closed just before the server stops; viser warns of
    no message queued on a closed connection (it warns once per closed buffer)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        bench = Workbench(WorkbenchOptions(port=free_port(), model="benchmark", course=None,
                                           max_sessions=TABS, publish_rate=30.0),
                          plant_factory=LinearStandInPlant).start()
        tabs = [TabClient(bench.url) for _ in range(TABS)]
        try:
            wait_for(lambda: len(bench.sessions) == TABS and
                     all(bench.sessions.sessions.values()), timeout=60.0)
            wait_for(lambda: all(t.received_since(0.0) for t in tabs), timeout=30.0)
            for tab in tabs[:TABS // 2]:
                tab.close()
            wait_for(lambda: bench.sessions.freed == TABS // 2, timeout=60.0)
        finally:  # the other half closed while the server stops (the ten-tab test's order)
            for tab in tabs:
                tab.close()
            bench.stop()
    closed = [str(w.message) for w in caught if "closed connection" in str(w.message)]
    assert closed == []
