"""Issue 14 parts 4-6 in one tab's session: the pinned design, the push's size and arrow, the
wind's arrow and readout, the geometry side view, and sharing and export, hooked into
``workbench.gui.session.Session`` at three points: construction, a new eigenvalue sweep (on
the eigen worker's thread: the slow parts, the comparison table and the drawing, are made
there) and each drawn frame (on viser's event loop, inside ``atomic``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model.files import Model
from ..model.geometry import geometry_from_benchmark
from .geometry_view import geometry_caption, side_view
from .pin import PinnedDesign
from .push_view import PushView
from .run_record import RunRecord
from .sharing import Sharing
from .simulation import model_bodies
from .wind_view import WindView

if TYPE_CHECKING:
    from .session import Session

MAIN_PANEL_WIDTH = 400
"""Pixels of the main panel: room for the wider label column of ``LABEL_STYLE``."""

LABEL_STYLE = ("<style>label wbr { display: none; } "
               "div:has(> p > label[for]) { width: 9em !important; }</style>")
"""viser 1.1.1 gives every input's label a 7.25 em column (less in folders) and may break it
after any "/" or "." (a ``<wbr>``), so "Wind speed (m/s)" wrapped as "(m/" + "s)" and
"Slow motion (x0.25)" as "(x0." + "25)". This page style removes those break points and
widens the column to 9 em, which fits every label on one line (the browser test measures it)."""


def geometry_key(model: Model) -> tuple[float, ...]:
    """What the side view draws: w, c, lam, rR, rF."""
    p = model.benchmark
    return (p.w, p.c, p.lam, p.rR, p.rF)


class Views:
    """The additions of one session (see the module docstring)."""

    def __init__(self, session: Session, *, on_error: Callable[[str], None]) -> None:
        gui, scene = session.target.gui, session.target.scene
        controls = session.controls
        self.session = session
        self.record = RunRecord()
        gui.main_panel.set_width(MAIN_PANEL_WIDTH)
        self.label_style = gui.add_html(LABEL_STYLE)
        self.push = PushView(gui, scene, controls, write=session.write, on_error=on_error)
        below = controls.readouts.order
        self.wind = WindView(gui, scene, order=below - 0.3)
        self.sharing = Sharing(gui, self.record, settings=lambda: session.simulation.settings,
                               post=session.events.post, on_error=on_error, order=below - 0.2,
                               model_label=lambda: session.model_menu.label_of(
                                   session.linear_model or session.simulation.base_model),
                               choose_model=session.model_menu.choose)
        self.drawn_geometry: tuple[float, ...] | None = None
        self._live: tuple[Any, frozenset[str]] | None = None
        with session.plots_panel.add_tab("Design"):
            self.pin = PinnedDesign(gui, scene, session.eigen_plot,
                                    current=lambda: (session.eigen_model, session.eigen_result),
                                    bodies_of=model_bodies, write=session.write)
            self.geometry_title = gui.add_markdown("**Side view** (follows the sliders)")
            self.geometry_image = gui.add_image(np.full((24, 42, 3), 255, dtype=np.uint8),
                                                format="png")
            self.geometry_caption = gui.add_markdown("")

    def eigen_ready(self, model: Model) -> None:
        """On the eigen worker's thread: the comparison table, the root locus (if shown) and,
        if the geometry changed, the side view."""
        self.pin.eigen_ready(model)
        self.session.root_locus.eigen_ready(self.session.eigen_result)
        key = geometry_key(model)
        if key != self.drawn_geometry:
            self.drawn_geometry = key
            image = side_view(model)
            caption = geometry_caption(geometry_from_benchmark(model.benchmark))
            self.session.write(lambda: self._draw_geometry(image, caption))

    def _draw_geometry(self, image: np.ndarray, caption: str) -> None:
        if self.session.closing:
            return
        self.geometry_image.image = image
        self.geometry_caption.content = caption

    def live_fields(self) -> frozenset[str]:
        """The current scenario's modelled settings (cached per settings object)."""
        settings = self.session.simulation.settings
        if self._live is None or self._live[0] is not settings:
            self._live = (settings, frozenset(self.session.simulation.live_fields))
        return self._live[1]

    def frame(self, snapshot: Any) -> None:
        """On viser's event loop, inside ``atomic``: record the run, move the arrows and the
        ghost, update the wind readout and the link."""
        settings = self.session.simulation.settings
        self.record.append(snapshot)
        position = np.asarray(snapshot.position, dtype=float)
        origin = np.array([position[0], position[1], position[2] if position.size > 2 else 0.0])
        self.push.frame(snapshot, origin)
        self.wind.frame(settings, snapshot.yaw, "wind_speed" in self.live_fields())
        self.pin.frame(snapshot.yaw, snapshot.roll, snapshot.steer)
        self.sharing.frame(settings)

