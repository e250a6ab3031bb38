"""The Lessons tab: a menu of the guided lessons in ``static/lessons/`` and their checks.

Choosing a lesson sets up the workbench the way the controls would: it posts the lesson's
model (``SetModel``), scenario and settings (``SetValue``) to the session's event queue, and
shows the lesson's text and steps. A model the 3D plant cannot carry (the two-mass-skate
bicycle's skate wheels) goes to the eigenvalue plot only (``show_model``, until the next
lesson: ``show_model(None)``), and the tab says so.

Each check has a number box and a Check button. The answer is compared with the value the
library measures (``workbench.experiments.lessons.check_answer``), computed once per check on
a thread of its own (the tyre-plant checks take seconds), and the verdict shows the measured
value beside the published one and its source. Every write to the panel goes through
``write`` (viser's event loop).
"""

from __future__ import annotations

import threading
from typing import Any, Callable

import viser

from ..core.errors import ModelError
from ..experiments.lessons import Check, CheckResult, Lesson, check_answer, lesson_names, \
    load_lesson, measured_value
from ..model.files import Model, load_model
from .events import EventQueue, SetModel, SetValue
from .model_switch import plant_can_carry

CHOOSE = "(choose a lesson)"


def lesson_label(lesson: Lesson) -> str:
    """The menu entry of a lesson: its file's letter and its title."""
    return f"{lesson.name.split('_')[0]}) {lesson.title}"


def check_key(lesson: Lesson, index: int) -> str:
    """The short name of a lesson's check on the page, e.g. ``a1``."""
    return f"{lesson.name.split('_')[0]}{index + 1}"


def lesson_markdown(lesson: Lesson) -> str:
    """The lesson's text and numbered steps (its title is the folder's label)."""
    steps = "\n".join(f"{k}. {step}" for k, step in enumerate(lesson.steps, start=1))
    return (f"Scenario **{lesson.scenario}**, model **{lesson.model}**."
            f"\n\n{lesson.text.strip()}\n\n#### Steps\n\n{steps}")


def verdict_markdown(check: Check, result: CheckResult) -> str:
    """Right or wrong, with the measured value beside the published one and its source."""
    unit = result.unit
    word = "**Right**" if result.correct else "**Not quite**"
    return (f"{word}: you said {result.answer:g} {unit}; measured here "
            f"**{result.measured:.4g} {unit}** (right within +-{result.tolerance:g}); "
            f"published {result.published:.4g} {unit} ({check.source}).")


class LessonsTab:
    """The tab's menu, one folder per lesson (shown when chosen) and its checks."""

    def __init__(self, gui: viser.GuiApi, *, events: EventQueue,
                 write: Callable[[Callable[[], Any]], Any],
                 show_model: Callable[[Model | None], None]) -> None:
        self.events = events
        self.write = write
        self.show_model = show_model
        self.lessons = {name: load_lesson(name) for name in lesson_names()}
        self.by_label = {lesson_label(lesson): lesson for lesson in self.lessons.values()}
        self.current: Lesson | None = None
        self.measured: dict[str, float] = {}
        self._lock = threading.Lock()
        self.menu = gui.add_dropdown("Lesson", (CHOOSE, *self.by_label), initial_value=CHOOSE)
        self.note = gui.add_markdown("Choose a lesson: it sets up the workbench for you.")
        self.folders: dict[str, Any] = {}
        self.answers: dict[str, Any] = {}
        self.verdicts: dict[str, Any] = {}
        self.checks: dict[str, Check] = {}
        for lesson in self.lessons.values():
            with gui.add_folder(lesson.title, visible=False) as folder:
                gui.add_markdown(lesson_markdown(lesson))
                for k, check in enumerate(lesson.checks):
                    key = check_key(lesson, k)
                    gui.add_markdown(f"**{key}.** {check.question}")
                    self.answers[key] = gui.add_number(f"Answer {key} ({check.unit})", 0.0,
                                                       step=0.001)
                    button = gui.add_button(f"Check {key}")
                    button.on_click(lambda _, key=key: self._check_clicked(key))
                    self.verdicts[key] = gui.add_markdown("")
                    self.checks[key] = check
            self.folders[lesson.name] = folder
        self.menu.on_update(lambda _: self._chosen(self.menu.value))

    def _chosen(self, label: str) -> None:
        lesson = self.by_label.get(label)
        if lesson is not None:
            self.open(lesson.name)

    def open(self, name: str) -> None:
        """Set the workbench up for lesson ``name`` (module docstring) and show it."""
        lesson = self.lessons[name]
        self.current = lesson
        model = load_model(lesson.model)
        if plant_can_carry(model):
            self.show_model(None)
            self.events.post(SetModel(model))
            note = f"Set up: **{lesson.model}** in **{lesson.scenario}**."
        else:
            self.show_model(model)
            note = (f"**{lesson.model}** exists in the linear model only (its wheels are "
                    "skates, which the 3D plant cannot roll): the eigenvalue plot shows it "
                    "until you choose another lesson; the 3D bicycle stays as it was.")
        self.events.post(SetValue("scenario", lesson.scenario))
        for field, value in lesson.settings.items():
            self.events.post(SetValue(field, value))
        self.write(lambda: self._show(lesson, note))

    def _show(self, lesson: Lesson, note: str) -> None:
        for lesson_name, folder in self.folders.items():
            folder.visible = lesson_name == lesson.name
        self.note.content = note
        label = lesson_label(lesson)
        if self.menu.value != label:
            self.menu.value = label

    def measure(self, key: str) -> float:
        """The library's value for check ``key`` (computed once, then remembered)."""
        with self._lock:
            if key in self.measured:
                return self.measured[key]
        value = measured_value(self.checks[key])
        with self._lock:
            self.measured[key] = value
        return value

    def check(self, key: str, answer: Any) -> CheckResult:
        """Check ``answer`` for check ``key`` against the measured value; show the verdict."""
        check = self.checks[key]
        result = check_answer(check, answer, measured=self.measure(key))
        text = verdict_markdown(check, result)
        self.write(lambda: setattr(self.verdicts[key], "content", text))
        return result

    def _check_clicked(self, key: str) -> None:
        """On viser's thread pool: measure and check on a thread of its own."""
        answer = self.answers[key].value
        self.write(lambda: setattr(self.verdicts[key], "content", "Measuring..."))
        threading.Thread(target=self._check_quietly, args=(key, answer), daemon=True,
                         name=f"lesson-check-{key}").start()

    def _check_quietly(self, key: str, answer: Any) -> None:
        try:
            self.check(key, answer)
        except ModelError as error:
            message = f"**Cannot check:** {error}"
            self.write(lambda: setattr(self.verdicts[key], "content", message))
