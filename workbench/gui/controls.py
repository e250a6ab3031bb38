"""The control panel: scenario menu, sliders, buttons, readouts and the status line.

Callbacks run on viser's thread pool and only post events (``workbench.gui.events``); they
never touch the plant. Values the server writes back into a control (after a reset or a
refused value) are flagged so their ``on_update`` does not post them again.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Iterable

import viser

from .events import EventQueue, Push, Reset, SetPaused, SetSpeedFactor, SetValue
from .settings import Settings
from .slider_limits import LIMITS
from .snapshot import Snapshot

SLOW_MOTION_FACTOR = 0.25

BICYCLE_FIELDS = ("trail", "head_angle_deg", "launch_speed")
ENVIRONMENT_FIELDS = ("wind_speed", "wind_from_deg", "power", "rider_mass", "cda")


class Controls:
    """Builds the panel on ``gui`` and posts the user's changes to ``events``."""

    def __init__(self, gui: viser.GuiApi, events: EventQueue, settings: Settings, *,
                 scenarios: Iterable[str], live_fields: Iterable[str],
                 speed_factor: float = 1.0, paused: bool = False,
                 write: Callable[[Callable[[], Any]], Any] = lambda draw: draw()) -> None:
        self.events = events
        self.write = write
        self.paused = paused
        self.speed_factor = speed_factor
        self._writing = False
        self.status = gui.add_markdown("**Starting...**")
        scenario_names = tuple(scenarios) or (settings.scenario,)
        self.scenario = gui.add_dropdown("Scenario", scenario_names,
                                         initial_value=settings.scenario)
        self.scenario.on_update(lambda _: self._post_value("scenario", self.scenario.value))
        self.play = gui.add_button("Play" if paused else "Pause", icon=None)
        self.reset = gui.add_button("Reset")
        self.push_force, self.push_duration = 10.0, 0.1
        """The next push's size (N) and duration (s), set by ``workbench.gui.push_view``."""
        self.push = gui.add_button("Push (10 N, 0.1 s)")
        self.slow_motion = gui.add_checkbox("Slow motion (x0.25)", speed_factor < 1.0)
        self.follow = gui.add_checkbox("Camera follows", True)
        self.play.on_click(lambda _: self._toggle_pause())
        self.reset.on_click(lambda _: self.events.post(Reset()))
        self.push.on_click(lambda _: self.events.post(Push(self.push_force,
                                                             self.push_duration)))
        self.slow_motion.on_update(lambda _: self._post_speed())
        self.sliders: dict[str, Any] = {}
        live = set(live_fields)
        for folder_label, fields in (("Bicycle", BICYCLE_FIELDS),
                                     ("Rider and environment", ENVIRONMENT_FIELDS)):
            with gui.add_folder(folder_label):
                for name in fields:
                    self.sliders[name] = self._slider(gui, name, getattr(settings, name),
                                                      live=name in live)
        self.readouts = gui.add_markdown("")

    def _slider(self, gui: viser.GuiApi, name: str, value: float, *, live: bool) -> Any:
        limit = LIMITS[name]
        slider = gui.add_slider(
            limit.label, min=limit.low, max=limit.high, step=limit.step,
            initial_value=min(max(value, limit.low), limit.high), disabled=not live,
            hint=None if live else "not modelled in this scenario")
        slider.on_update(lambda _: self._post_value(name, slider.value))
        return slider

    def _post_value(self, name: str, value: Any) -> None:
        if not self._writing:
            self.events.post(SetValue(name, value))

    def _toggle_pause(self) -> None:
        self.paused = not self.paused
        label = "Play" if self.paused else "Pause"
        self.write(lambda: setattr(self.play, "label", label))
        self.events.post(SetPaused(self.paused))

    def _post_speed(self) -> None:
        self.speed_factor = SLOW_MOTION_FACTOR if self.slow_motion.value else 1.0
        self.events.post(SetSpeedFactor(self.speed_factor))

    def show_settings(self, settings: Settings, live_fields: Iterable[str]) -> None:
        """Write the server's settings back into the controls without re-posting them."""
        live = set(live_fields)
        self._writing = True
        try:
            if self.scenario.value != settings.scenario:  # set by a lesson, not the menu
                self.scenario.value = settings.scenario
            for name, slider in self.sliders.items():
                value = float(getattr(settings, name))
                if not math.isclose(slider.value, value, abs_tol=1e-9):
                    slider.value = value
                slider.disabled = name not in live
        finally:
            self._writing = False

    def show_status(self, text: str) -> None:
        """Replace the status line (falls, refused values, errors)."""
        if self.status.content != text:
            self.status.content = text

    def show_readouts(self, snapshot: Snapshot, simulation_rate: float, frame_rate: float,
                      behind: str = "") -> None:
        """The readout table: forward speed (ground speed along the heading), cadence,
        distance, time, roll, steer, rates, and ``behind`` (why the ride is slower than
        asked) when there is a reason. Below the buttons, so a changing note never moves
        them."""
        rows = [("Forward speed", f"{snapshot.speed:.2f} m/s ({snapshot.speed * 3.6:.1f} km/h)"),
                ("Cadence", f"{snapshot.cadence_rpm:.0f} rpm"),
                ("Distance", f"{snapshot.distance:.1f} m"),
                ("Elapsed time", f"{snapshot.time:.2f} s"),
                ("Roll", f"{math.degrees(snapshot.roll):+.2f} deg"),
                ("Steer", f"{math.degrees(snapshot.steer):+.2f} deg")]
        rows += [(label, value) for label, value in snapshot.readouts.items()]
        rows.append(("Simulated / wall time", f"{simulation_rate:.2f} at {frame_rate:.0f} fps"
                     + (f": **{behind}**" if behind else "")))
        text = "| | |\n|---|---|\n" + "\n".join(f"| {label} | {value} |"
                                              for label, value in rows)
        if self.readouts.content != text:  # unchanged text is not sent again
            self.readouts.content = text
