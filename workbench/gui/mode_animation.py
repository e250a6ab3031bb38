"""Mode shapes on the 3D bicycle: pick weave, capsize or castering and a speed, press Animate.

The library computes everything: the eigenvalue and (roll, steer) eigenvector of the linear
model at that speed (``workbench.reduced.modes.mode_shape``), its motion in roll, steer, yaw
and lateral position slowed to a visible rate and scaled to a visible roll
(``mode_trajectory``), and the bodies' poses along it (``workbench.reduced.mode_poses``).
Animate pauses the simulation and plays the clip in a loop on the scene
(``Scene.show_poses``, written on viser's event loop); Stop releases the scene and gives the
simulation back its own pause state.

The bicycle animated is ``model()``: the one the eigenvalue plot shows. When that is a
bicycle the 3D plant cannot carry (lesson c's two-mass-skate bicycle, Kooijman et al. 2011),
its own eigenvector is animated on a drawing of it (``workbench.gui.skate_drawing``: point
masses, frames, skates), the plant's bicycle hidden meanwhile, and the summary says so.
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from collections.abc import Callable
from typing import Any

import viser

from ..core.errors import ModelError
from ..model.files import Model
from ..reduced.mode_poses import linear_poses
from ..reduced.modes import ModeShape, ModeTrajectory, mode_shape, mode_trajectory
from .events import EventQueue, SetPaused
from .model_switch import plant_can_carry
from .scene import Scene
from .skate_drawing import LinearDrawing

MODES = ("weave", "capsize", "castering")
ROLL_AMPLITUDE_DEG = 10.0
"""Largest drawn roll of a mode (the eigenvector's scale is arbitrary: this makes it visible)."""
CLIP_SECONDS = 6.0
"""Length of the looped clip (animation seconds)."""
FRAME_RATE = 30.0


def drawing_note(model: Model) -> str:
    """What the animation shows when the model is not the plant's bicycle."""
    return (f"Animated: **{model.name}**'s own eigenvector, on a drawing of it (point masses, "
            "frames, skates: the 3D plant cannot roll skates), the 3D bicycle hidden until "
            "**Stop**.")


def describe(shape: ModeShape, trajectory: ModeTrajectory) -> str:
    """The numbers shown beside the animation: eigenvalue, frequency, damping ratio, time to
    double or halve, steer/roll ratio and phase, and how the clip is slowed and scaled."""
    s = shape.eigenvalue
    value = f"{s.real:+.3f} {'+' if s.imag >= 0 else '-'} {abs(s.imag):.3f}i" \
        if shape.oscillatory else f"{s.real:+.3f}"
    if shape.time_to_double_s is not None:
        change = f"grows: doubles in {shape.time_to_double_s:.2f} s"
    elif shape.time_to_halve_s is not None:
        change = f"dies away: halves in {shape.time_to_halve_s:.2f} s"
    else:
        change = "neither grows nor dies away"
    ratio = shape.steer_to_roll
    phase = shape.steer_phase_deg
    lines = [f"**{shape.mode.capitalize()} at {shape.speed:.2f} m/s**: eigenvalue {value} 1/s",
             f"frequency {shape.frequency_hz:.3f} Hz, damping ratio {shape.damping_ratio:.3f}, "
             f"{change}",
             "steer/roll " + (f"{ratio:.3f}" if math.isfinite(ratio) else "inf (no roll)")
             + (f", steer {'leads' if phase > 0 else 'lags'} roll by {abs(phase):.1f} deg"
                if shape.oscillatory else ""),
             f"shown at x{trajectory.slow_motion:.2f} speed, roll scaled to "
             f"+-{ROLL_AMPLITUDE_DEG:.0f} deg" + (" (steady: damping not shown)"
                                                  if shape.oscillatory else "")]
    return "\n\n".join(lines)


class ModeAnimation:
    """The Mode shapes controls (mode menu, speed, Animate, Stop, the numbers) and the
    animation thread that drives ``scene``. ``model()`` is the bicycle drawn;
    ``resume_paused()`` the pause state to give back on Stop (the Play button's)."""

    def __init__(self, gui: viser.GuiApi, *, scene: Scene, events: EventQueue,
                 write: Callable[[Callable[[], Any]], Any], model: Callable[[], Model],
                 resume_paused: Callable[[], bool]) -> None:
        self.scene = scene
        self.events = events
        self.write = write
        self.model = model
        self.resume_paused = resume_paused
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.shape: ModeShape | None = None
        self.trajectory: ModeTrajectory | None = None
        self.frames_shown = 0
        self.shown: deque[tuple[float, float]] = deque(maxlen=600)
        """(world roll, world steer) of the latest frames drawn, for tests and readouts."""
        self.drawing: LinearDrawing | None = None
        """The drawing of a bicycle the plant cannot carry, while its mode plays."""
        with gui.add_folder("Mode shapes"):
            self.mode = gui.add_dropdown("Mode", MODES, initial_value="weave")
            self.speed = gui.add_number("Mode speed (m/s)", initial_value=5.0, min=0.0,
                                        max=12.0, step=0.1)
            self.animate_button = gui.add_button("Animate")
            self.stop_button = gui.add_button("Stop")
            self.summary = gui.add_markdown("Pick a mode and a speed, then **Animate**.")
        self.animate_button.on_click(lambda _: self.animate(self.mode.value,
                                                            float(self.speed.value)))
        self.stop_button.on_click(lambda _: self.stop())

    @property
    def animating(self) -> bool:
        """True while the clip plays."""
        return self._thread is not None and self._thread.is_alive()

    def animate(self, mode: str, speed: float) -> None:
        """Pause the simulation and play ``mode`` at ``speed`` (m/s) on the bicycle; a mode
        the model does not have at that speed is said in the summary instead."""
        self._halt()
        model = self.model()
        try:
            shape = mode_shape(model.benchmark, speed, mode)
            trajectory = mode_trajectory(shape, duration_s=CLIP_SECONDS,
                                         roll_amplitude_rad=math.radians(ROLL_AMPLITUDE_DEG),
                                         samples=int(CLIP_SECONDS * FRAME_RATE) + 1,
                                         growth=not shape.oscillatory)
        except ModelError as error:
            message = f"**No {mode} to show:** {error}"
            self.write(lambda: setattr(self.summary, "content", message))
            return
        self.shape, self.trajectory = shape, trajectory
        drawn = not plant_can_carry(model)
        text = describe(shape, trajectory) + (f"\n\n{drawing_note(model)}" if drawn else "")
        self.write(lambda: setattr(self.summary, "content", text))
        self.events.post(SetPaused(True))
        self._stop.clear()
        self._thread = threading.Thread(target=self._play, args=(trajectory, model, drawn),
                                        name="mode-animation", daemon=True)
        self._thread.start()

    def _halt(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(2.0)
            self._thread = None

    def stop(self) -> None:
        """Stop the clip, release the scene, and give the simulation its pause state back."""
        was_animating = self.animating
        self._halt()
        self.write(self._release)
        if was_animating:
            self.events.post(SetPaused(self.resume_paused()))

    def _play(self, trajectory: ModeTrajectory, model: Model, drawn: bool) -> None:
        """The animation thread: one frame of the looped clip every 1 / FRAME_RATE s, on the
        plant's bodies or (``drawn``) on the drawing of ``model``."""
        parameters = model.benchmark
        start = time.monotonic()
        n = len(trajectory.time_s)
        while not self._stop.is_set():
            elapsed = (time.monotonic() - start) % CLIP_SECONDS
            k = min(int(elapsed * FRAME_RATE), n - 1)
            roll, steer = float(trajectory.roll[k]), float(trajectory.steer[k])
            yaw, lateral = float(trajectory.yaw[k]), float(trajectory.lateral[k])
            if drawn:
                self.write(lambda r=roll, s=steer, y=yaw, q=lateral:
                           self._draw_model(model, r, s, y, q))
            else:
                poses = linear_poses(self.scene.bodies, parameters, roll=roll, steer=steer,
                                     yaw=yaw, lateral=lateral)
                self.write(lambda p=poses, r=roll, s=steer: self._draw(p, r, s))
            self._stop.wait(1.0 / FRAME_RATE)

    def _draw(self, poses: dict[str, Any], roll: float, steer: float) -> None:
        if self._stop.is_set():
            return
        self.scene.show_poses(poses)
        self.shown.append((roll, steer))
        self.frames_shown += 1

    def _draw_model(self, model: Model, roll: float, steer: float, yaw: float,
                    lateral: float) -> None:
        """Pose the drawing of ``model`` (made, and the plant's bodies hidden, at the first
        frame)."""
        if self._stop.is_set():
            return
        if self.drawing is None or self.drawing.model is not model:
            self._remove_drawing()
            self.drawing = LinearDrawing(self.scene.api, model)
            self._show_plant(False)
        self.scene.show_poses({})
        self.drawing.show(roll=roll, steer=steer, yaw=yaw, lateral=lateral)
        self.shown.append((roll, steer))
        self.frames_shown += 1

    def _show_plant(self, visible: bool) -> None:
        self.scene.show_bodies(visible)

    def _remove_drawing(self) -> None:
        if self.drawing is not None:
            self.drawing.remove()
            self.drawing = None
            self._show_plant(True)

    def _release(self) -> None:
        """On viser's event loop: the drawing gone, the plant's bodies back to the scene."""
        self._remove_drawing()
        self.scene.release()
