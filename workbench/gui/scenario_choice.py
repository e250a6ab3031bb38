"""The ``Scenario`` the page runs: a library scenario built from the settings, or the user's
own (handed to ``workbench.serve``) with the sliders the user moved applied to it.

The user's scenario runs as it is (the same run as ``workbench.run(scenario)``) until a
slider is moved; then the moved sliders replace what they set: the trail and head angle (the
model), the launch speed (the initial speed), the power (a constant power instead of a trace),
the CdA, and the wind (a constant wind instead of a profile). ``user_live_fields`` says which
sliders apply to it; ``check_viewable`` refuses what the page cannot show.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Iterable

from ..components.drag import Wind
from ..core.errors import ModelError
from ..model.files import Model
from ..scenario import library
from ..scenario.library import COURSE_DT
from ..scenario.parts import AccurateStepping, ModelChoice
from ..scenario.scenario import Scenario
from .scenario_menu import (
    AIR_AND_POWER_FIELDS,
    GEOMETRY_FIELDS,
    SELF_STABILITY,
    STEP_STEER,
    TIME_TRIAL,
)
from .settings import Settings


def library_scenario(settings: Settings, model: Model, *, course: Any, dt: float) -> Scenario:
    """The library scenario (``workbench.scenario.library``) of ``settings.scenario`` on
    ``model``, launched at the launch speed and roll rate (a time trial at the course's
    start, with the course's own time step if ``dt`` is finer)."""
    name = settings.scenario
    wind = Wind.constant(settings.wind_speed, settings.wind_from_deg)
    if name == TIME_TRIAL:
        if course is None:
            raise ModelError("the time trial needs a course (--course FILE)",
                             field="scenario", value=TIME_TRIAL)
        return library.time_trial(model, course, speed=settings.launch_speed,
                                  power=settings.power, cda=settings.cda, wind=wind,
                                  dt=max(dt, COURSE_DT))
    if name == SELF_STABILITY:
        return library.self_stability(model, speed=settings.launch_speed,
                                      roll_rate=settings.launch_roll_rate, dt=dt)
    ride = library.step_steer if name == STEP_STEER else library.free_ride
    return ride(model, speed=settings.launch_speed, power=settings.power, cda=settings.cda,
                wind=wind, roll_rate=settings.launch_roll_rate, dt=dt)


def rides_crank_power(scenario: Scenario) -> bool:
    """True when the scenario's rider drives the crank power against drag (the run has a
    power input and an aerodynamic load the sliders can set)."""
    return scenario.has_rider and scenario.rider.pedalling == "none"


def user_live_fields(scenario: Scenario) -> tuple[str, ...]:
    """The sliders that apply to the user's scenario: the geometry and launch speed always,
    the wind, power and CdA when its rider rides the crank power."""
    return GEOMETRY_FIELDS + (AIR_AND_POWER_FIELDS if rides_crank_power(scenario) else ())


def check_viewable(scenario: Scenario) -> Scenario:
    """``scenario`` if the page can run it live; else one ModelError naming the field."""
    if not isinstance(scenario, Scenario):
        raise ModelError("serve() shows a workbench.Scenario (Scenario.from_toml(path))",
                         field="scenario", value=type(scenario).__name__)
    if isinstance(scenario.stepper, AccurateStepping):
        raise ModelError("the live view steps the fast stepper; run the accurate stepper "
                         "with `workbench simulate` (stepper = \"fast\" to watch it)",
                         source=scenario.source or None, field="stepper", value="accurate")
    if scenario.time_limit <= 0.0:
        raise ModelError("the live view needs a duration or a finish distance",
                         source=scenario.source or None, field="duration")
    return scenario


def user_run(scenario: Scenario, settings: Settings, model: Model,
             edited: Iterable[str]) -> Scenario:
    """The user's ``scenario`` on ``model`` (its own, edited by the geometry sliders) with
    the ``edited`` settings applied (module docstring)."""
    moved = set(edited)
    run = replace(scenario, model=ModelChoice(name=model.name, loaded=model))
    if "launch_speed" in moved:
        run = replace(run, initial=replace(run.initial, speed=settings.launch_speed))
    rider = run.rider
    if "power" in moved:
        rider = replace(rider, power=settings.power)
    if "cda" in moved:
        rider = replace(rider, cda=settings.cda)
    environment = run.environment
    if moved & {"wind_speed", "wind_from_deg"}:
        environment = replace(environment,
                              wind=Wind.constant(settings.wind_speed, settings.wind_from_deg))
    return replace(run, rider=rider, environment=environment)


def user_settings(scenario: Scenario, settings: Settings) -> Settings:
    """``settings`` with the user's scenario's own launch speed, and its constant power, CdA
    and constant wind where it has them (a power trace or a wind profile leaves the slider
    where it is until it is moved)."""
    values: dict[str, float] = {"launch_speed": float(scenario.initial.speed)}
    power = scenario.rider.power
    if isinstance(power, (int, float)):
        values["power"] = float(power)
    if scenario.rider.cda is not None:
        values["cda"] = float(scenario.rider.cda)
    wind = scenario.environment.wind
    if wind.kind == "constant":
        values["wind_speed"] = float(wind.speeds[0])
        values["wind_from_deg"] = float(wind.from_deg[0])
    return replace(settings, **values)
