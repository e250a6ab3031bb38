"""``Scenario``: everything a run needs, as one frozen dataclass and as one TOML file.

``Scenario.from_toml(path)`` reads a file (``docs/scenarios.md`` lists the keys; the files in
``scenarios/`` are examples), ``scenario.to_toml()`` writes the same thing back, and
``workbench.scenario.simulation.run(scenario)`` runs it. A new scenario is one TOML file of
data, no code.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from ..plant.road_surface import FlatRoad
from .parts import (
    Contact,
    Controllers,
    Disturbances,
    Environment,
    FastStepping,
    InitialState,
    ModelChoice,
    RiderInputs,
    Road,
    RollingContact,
    Stepping,
)
from .toml_form import parse_parts, read_parts, scenario_text

FINISH_CAP_SPEED = 5.0
"""A run to a finish distance without a duration is capped at the time the finish takes at
this speed (m/s), times four (a rider who cannot average 1.25 m/s does not finish)."""


@dataclass(frozen=True)
class Scenario:
    """A run, as data (see the module docstring and ``workbench.scenario.parts``).

    ``dt`` (s) is the time step; the run lasts ``duration`` s, or until ``finish_m`` m along
    the road (then ``duration`` is the time cap: by default ``4 finish_m / 5 m/s``); a row is
    recorded every ``sample_interval`` s (None: every step). ``source`` is the file it was
    read from (relative paths in it are relative to that file's folder)."""

    model: ModelChoice = field(default_factory=ModelChoice)
    initial: InitialState = field(default_factory=InitialState)
    road: Road = field(default_factory=FlatRoad)
    environment: Environment = field(default_factory=Environment)
    rider: RiderInputs = field(default_factory=RiderInputs)
    controllers: Controllers = field(default_factory=Controllers)
    disturbances: Disturbances = field(default_factory=Disturbances)
    contact: Contact = field(default_factory=RollingContact)
    stepper: Stepping = field(default_factory=FastStepping)
    dt: float = 0.001
    duration: float | None = None
    finish_m: float | None = None
    sample_interval: float | None = None
    name: str = ""
    description: str = ""
    source: str = field(default="", compare=False)

    @property
    def time_limit(self) -> float:
        """The run's duration or time cap (s)."""
        if self.duration is not None:
            return float(self.duration)
        return 4.0 * float(self.finish_m or 0.0) / FINISH_CAP_SPEED

    @property
    def directory(self) -> Path:
        """The folder relative paths of the scenario are read from."""
        return Path(self.source).parent if self.source else Path.cwd()

    @property
    def has_rider(self) -> bool:
        """True when a rider drives (power, a held speed or pedalling): such a run can stall."""
        rider = self.rider
        return rider.power is not None or rider.target_speed is not None or \
            rider.pedalling != "none"

    def with_duration(self, duration: float) -> "Scenario":
        """The same scenario for ``duration`` s."""
        return replace(self, duration=float(duration))

    @classmethod
    def from_toml(cls, path: str | Path) -> "Scenario":
        """Read and check a scenario file; ModelError names the file, key and value of any
        problem."""
        return cls(**read_parts(path))

    @classmethod
    def from_text(cls, text: str, *, source: str = "") -> "Scenario":
        """A scenario from TOML text (``source`` names it in errors and anchors relative
        paths)."""
        return cls(**parse_parts(text, source=source))

    def to_toml(self) -> str:
        """The scenario as TOML text (``from_text(to_toml())`` gives it back: a course in
        memory as its points, a power trace read from a file as that file); ModelError for
        what a file cannot hold (a power given as any other function)."""
        return scenario_text(self)

