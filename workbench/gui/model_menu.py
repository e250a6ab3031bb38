"""The page's Model menu, beside the scenario menu: put another bicycle on the page.

It lists the bicycle models shipped in ``models/`` (``shipped_model_names``: the names
``workbench model NAME`` takes, less the rider files that live there too) and, if it is not
one of them, the bicycle the server started with (``--model FILE``, a scenario's own model).
Choosing one takes the path a lesson takes (``workbench.gui.lessons_tab``): a bicycle the 3D
plant can carry is posted as ``SetModel`` (``workbench.gui.model_switch.switch_model`` then
sets the trail, head-angle and rider-mass sliders to the model's own and relaunches it); one
it cannot (the two-mass-skate bicycle's skate wheels, ``plant_can_carry``) goes to the
eigenvalue plot only (``show_linear``), and the note under the menu says so. A file that does
not load is refused with its one-line ``ModelError`` (``on_error``: the status line) and the
menu goes back to the bicycle shown.

The menu follows the bicycle shown, whoever chose it (``show``, each drawn frame, on viser's
event loop); a pinned design (``workbench.gui.pin``) stays pinned across a change of model,
so the comparison table, the curves and the ghost show the two bicycles side by side.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path

import viser

from ..core.errors import ModelError
from ..core.paths import MODELS_DIR
from ..model.files import Model, load_model
from ..model.toml_files import read_toml
from .events import EventQueue, SetModel
from .model_switch import plant_can_carry

LINEAR_ONLY_NOTE = ("**{name}** has skate wheels, which the 3D plant cannot roll: the "
                    "eigenvalue plot (and the comparison table) shows it; the 3D bicycle "
                    "stays as it was.")


def is_rider_file(path: Path) -> bool:
    """True for a rider file in ``models/`` (a ``[rider]`` table and no bicycle: no
    ``[benchmark]`` and no ``[[bodies]]``), which is not a model to ride. A file that does
    not parse is not a rider file: the menu lists it and choosing it says what is wrong."""
    try:
        data = read_toml(path)
    except ModelError:
        return False
    return "rider" in data and "benchmark" not in data and "bodies" not in data


@functools.cache
def shipped_model_names(directory: Path = MODELS_DIR) -> tuple[str, ...]:
    """The model names in ``directory`` (file stems, sorted), rider files left out; read once
    per process (a tab's panel is built on viser's event loop, which must not wait on
    files)."""
    return tuple(path.stem for path in sorted(directory.glob("*.toml"))
                 if not is_rider_file(path))


def _resolved(source: str) -> Path | None:
    return Path(source).resolve() if source else None


class ModelMenu:
    """The Model dropdown and its note (module docstring), placed at ``order`` in ``gui``.

    ``startup`` is the bicycle the server started with; ``show_linear(model)`` shows a
    bicycle on the eigenvalue plot instead of the plant's (None: the plant's again);
    ``on_error`` takes a refusal's one line."""

    def __init__(self, gui: viser.GuiApi, *, startup: Model, events: EventQueue,
                 show_linear: Callable[[Model | None], None],
                 on_error: Callable[[str], None], order: float | None = None, directory: Path = MODELS_DIR) -> None:
        self.events = events
        self.show_linear = show_linear
        self.on_error = on_error
        self.startup = startup
        self.entries: dict[str, Path | Model] = {
            name: directory / f"{name}.toml" for name in shipped_model_names(directory)}
        self.labels: dict[Path | None, str] = {path.resolve(): name for name, path in
                                               self.entries.items() if isinstance(path, Path)}
        startup_path = _resolved(startup.source)
        if startup_path in self.labels:
            self.startup_label = self.labels[startup_path]
        else:
            self.startup_label = f"{startup.name} (start-up)"
            self.entries = {self.startup_label: startup, **self.entries}
            if startup_path is not None:
                self.labels[startup_path] = self.startup_label
        self._shown: tuple[Model, str | None] | None = None
        """The model ``show`` was last given and its entry."""
        self._writing = False
        self.menu = gui.add_dropdown(
            "Model", tuple(self.entries), initial_value=self.startup_label, order=order,
            hint="the bicycle: its trail, head angle and rider mass become the sliders'")
        self.note = gui.add_markdown("", visible=False,
                                     order=None if order is None else order + 0.05)
        self.menu.on_update(lambda _: self._chosen(self.menu.value))

    def label_of(self, model: Model) -> str | None:
        """The menu entry of ``model`` (by its file), or None if it is not on the menu."""
        if model is self.startup:
            return self.startup_label
        return self.labels.get(_resolved(model.source))

    # -- from any thread ------------------------------------------------------------------
    def choose(self, label: str) -> Model | None:
        """Put the bicycle of entry ``label`` on the page (module docstring); the model, or
        None when it is refused (its one line goes to ``on_error``)."""
        try:
            entry = self.entries.get(label)
            if entry is None:
                raise ModelError(f"not on the menu (models: {', '.join(self.entries)})",
                                 field="model", value=label)
            model = entry if isinstance(entry, Model) else load_model(entry)
        except ModelError as error:
            self.on_error(str(error))
            return None
        if plant_can_carry(model):
            self.show_linear(None)
            self.events.post(SetModel(model))
        else:
            self.show_linear(model)
        return model

    def _chosen(self, label: str) -> None:
        if not self._writing:
            self.choose(label)

    # -- on viser's event loop ------------------------------------------------------------
    def show(self, model: Model) -> None:
        """Make the menu and its note show ``model`` (the bicycle on the page), without
        choosing it again; a model not on the menu leaves the menu as it is."""
        if self._shown is None or self._shown[0] is not model:
            self._shown = (model, self.label_of(model))
        label = self._shown[1]
        if label is not None and self.menu.value != label:
            self._writing = True
            try:
                self.menu.value = label
            finally:
                self._writing = False
        linear_only = not plant_can_carry(model)
        if self.note.visible != linear_only:
            self.note.content = LINEAR_ONLY_NOTE.format(name=label or model.name) \
                if linear_only else ""
            self.note.visible = linear_only
