"""The course's road ribbon is part of the time trial only (issue 11's note: the default
course was drawn at the origin under every scenario, "Your scenario" included): it is not
sent until the time trial is first chosen, and hidden (the ground grid back at zero) on the
other scenarios.

Without a browser: a presenter-mode ``Workbench`` on the shipped default course, the DART
plant (the time trial builds the tyre plant with its rider)."""

from __future__ import annotations

import pytest
from waiting import free_port, wait_for

from workbench.gui.app import Workbench, WorkbenchOptions
from workbench.gui.events import SetValue
from workbench.gui.scenario_menu import SELF_STABILITY, TIME_TRIAL


def test_the_course_ribbon_shows_on_the_time_trial_only():
    bench = Workbench(WorkbenchOptions(port=free_port(), publish_rate=20.0,
                                       shared=True)).start()
    try:
        session = bench.shared
        scene = session.scene
        wait_for(lambda: session.built and session.simulation.time > 0.1, 60.0, 0.05)
        assert bench.simulation.course is not None  # the default course is loaded ...
        assert scene.course_node is None and scene.ground_height == 0.0  # ... but not drawn
        session.events.post(SetValue("scenario", TIME_TRIAL))
        wait_for(lambda: scene.course_node is not None and scene.course_node.visible,
                 60.0, 0.05)
        assert scene.course is bench.simulation.course
        assert scene.ground_height == pytest.approx(scene.course_ground)
        drawn = scene.course_node
        session.events.post(SetValue("scenario", SELF_STABILITY))
        wait_for(lambda: not drawn.visible, 60.0, 0.05)
        assert scene.ground_height == 0.0
        session.events.post(SetValue("scenario", TIME_TRIAL))
        wait_for(lambda: drawn.visible, 60.0, 0.05)
        assert scene.course_node is drawn  # drawn once, shown again, not sent again
    finally:
        bench.stop()
