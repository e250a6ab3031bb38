"""The TOML form of a ``Scenario``: reading (every value checked through
``workbench.core.checks``, one-line ``ModelError`` naming the file, key and value) and writing.

```toml
name = "benchmark, 10 N push at 5 m/s"
model = "benchmark"       # a model name or a path (relative to the scenario file), or a
                          # [model] table: name, trail_m, head_angle_deg, rider_mass_kg,
                          # total_mass_kg
speed = 5.0               # m/s, forward speed of the rear hub
roll = 0.0                # rad, positive leaning right
steer = 0.0               # rad, positive turning left
roll_rate = 0.0           # rad/s
steer_rate = 0.0          # rad/s
heading = 0.0             # rad from +x (default: the road's start heading, else 0)
duration = 8.0            # s (with finish_m: the time cap)
finish_m = 2000.0         # m along the road (optional)
dt = 0.001                # s
stepper = "fast"          # or "accurate"
contact = "rolling"       # or "tyre": the model's [tyres] supply the ground forces (or a
                          # [contact] table with tyre changes)
steer_torque = 0.0        # N m, whole run
crank_torque = 0.0        # N m, whole run
sample_interval = 0.01    # s between recorded rows (default: every step)

[road]                    # type = "flat" (elevation), "sine" (amplitude, wavelength, phase),
type = "sine"             # "course" (file, start_m), "bends", "straight" (length_m) or
                          # "grade" (gradient)
amplitude = 0.005
wavelength = 2.0

[environment]             # rho (kg/m^3), wind_speed_mps, wind_from_deg (bearing, 0 north)
                          # or an [environment.wind] profile
[rider]                   # power_w, target_speed_mps, pedalling ("none", "fused",
                          # "jointed"), lean, cda_m2, crr, gears, cornering_limit_g;
                          # or a [rider.power_trace]
[controllers]             # balance (true/false), follower ("turn", "upright" or "none")
[step_steer]              # start_s, angle_deg, rise_s, hold_s (or step_steer = "paper")

[[push]]                  # any number: force_n, start_s, duration_s, body, at
force_n = 10.0
start_s = 0.5
duration_s = 0.1
body = "rear_frame"
```

The array and tyre tables (a power trace, a wind profile, a course by its points, tyre
changes) are read and written by ``workbench.scenario.toml_profiles``.
"""

from __future__ import annotations

import tomllib
from dataclasses import fields
from pathlib import Path
from typing import Any

from ..components.drag import Wind
from ..core.checks import check_steps
from ..core.errors import ModelError
from ..model.files import read_toml
from ..plant.road_surface import FlatRoad, SineRoad
from .parts import (
    FOLLOWERS,
    PAPER_STEP_STEER,
    PEDALLING,
    STEPPERS,
    BendsRoadSpec,
    Controllers,
    CourseRoadSpec,
    Disturbances,
    Environment,
    GradeRoad,
    InitialState,
    ModelChoice,
    Push,
    RiderInputs,
    RiderPowerTrace,
    StepSteer,
    StraightRoadSpec,
    kind_name,
)
from .toml_profiles import (
    COURSE_KEYS,
    contact_tables,
    course_values,
    power_trace_lines,
    read_contact,
    read_course_table,
    read_power_trace_table,
    read_wind_table,
    wind_lines,
)
from .toml_values import Reader, toml_lines

STATE_KEYS = {"speed": "scenario_speed_mps", "roll": "lean_rad", "steer": "lean_rad",
              "roll_rate": "rate_radps", "steer_rate": "rate_radps", "heading": "phase_rad",
              "x": "ground_position_m", "y": "ground_position_m"}
RUN_KEYS = {"duration": "duration_s", "finish_m": "course_distance_m", "dt": "time_step_s",
            "sample_interval": "sample_interval_s", "steer_torque": "torque_nm",
            "crank_torque": "torque_nm"}
TEXT_KEYS = ("model", "stepper", "contact", "name", "description")
TABLE_KEYS = ("road", "environment", "rider", "controllers", "step_steer", "push")
TOP_KEYS = (*TEXT_KEYS, *STATE_KEYS, *RUN_KEYS, *TABLE_KEYS)
MODEL_KEYS = {"name": None, "trail_m": "trail_m", "head_angle_deg": "head_angle_deg",
              "rider_mass_kg": "rider_mass_kg", "total_mass_kg": "total_mass_kg"}
ROAD_KEYS = {"flat": {"elevation": "elevation_m"},
             "sine": {"amplitude": "amplitude_m", "wavelength": "wavelength_m",
                      "phase": "phase_rad"},
             "course": COURSE_KEYS,
             "bends": {}, "straight": {"length_m": "course_distance_m"},
             "grade": {"gradient": "grade"}}
ENVIRONMENT_KEYS = {"rho": "rho_kgm3", "wind_speed_mps": "wind_speed_mps",
                    "wind_from_deg": "bearing_deg"}
RIDER_NUMBERS = {"power_w": "power_w", "target_speed_mps": "plant_speed_mps",
                 "cda_m2": "cda_m2", "crr": "crr", "cornering_limit_g": "lateral_g"}
RIDER_FLAGS = ("lean", "gears")
RIDER_KEYS = (*RIDER_NUMBERS, *RIDER_FLAGS, "pedalling", "power_trace")
STEP_KEYS = {"start_s": "start_time_s", "angle_deg": "step_steer_deg",
             "rise_s": "start_time_s", "hold_s": "start_time_s"}
PUSH_KEYS = {"force_n": "force_n", "start_s": "start_time_s", "duration_s": "duration_s"}
PUSH_AT = ("body", "system")


def read_parts(path: str | Path) -> dict[str, Any]:
    """The ``Scenario`` fields of a scenario file."""
    path = Path(path)
    if not path.is_file():
        raise ModelError("no such scenario file", field="scenario", value=str(path))
    return parts_of(read_toml(path), source=str(path))


def parse_parts(text: str, *, source: str = "") -> dict[str, Any]:
    """The ``Scenario`` fields of TOML text."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ModelError(f"not valid TOML ({error})", source=source or None,
                         field="scenario") from None
    return parts_of(data, source=source)


def parts_of(data: dict[str, Any], *, source: str) -> dict[str, Any]:
    """The ``Scenario`` fields of a parsed scenario table (see the module docstring)."""
    r = Reader(source)
    r.table(data, "scenario", TOP_KEYS)
    for key in ("model", "speed"):
        if key not in data:
            raise r.error("missing scenario key", key)
    if "duration" not in data and "finish_m" not in data:
        raise r.error("missing scenario key (a duration or a finish_m)", "duration")
    state = r.numbers({k: v for k, v in data.items() if k in STATE_KEYS}, STATE_KEYS, "")
    run = r.numbers({k: v for k, v in data.items() if k in RUN_KEYS}, RUN_KEYS, "")
    dt = run.get("dt", 0.001)
    if "duration" in run:
        check_steps(run["duration"], dt, source=source or None, field="duration")
    parts: dict[str, Any] = {
        "model": _model(r, data["model"]), "initial": InitialState(**state),
        "road": _road(r, data.get("road", {"type": "flat"})),
        "environment": _environment(r, data.get("environment", {})),
        "rider": _rider(r, data.get("rider", {}),
                        Path(source).parent if source else Path.cwd()),
        "controllers": _controllers(r, data.get("controllers", {})),
        "disturbances": _disturbances(r, data, run),
        "contact": read_contact(r, data.get("contact", "rolling")),
        "stepper": STEPPERS[r.text(data.get("stepper", "fast"), "stepper", STEPPERS)](),
        "dt": dt, "duration": run.get("duration"), "finish_m": run.get("finish_m"),
        "sample_interval": run.get("sample_interval"),
        "name": r.text(data.get("name", ""), "name"),
        "description": r.text(data.get("description", ""), "description"),
        "source": source}
    return parts


def _model(r: Reader, value: Any) -> ModelChoice:
    if isinstance(value, str):
        return ModelChoice(name=value)
    table = r.table(value, "model", MODEL_KEYS)
    if "name" not in table:
        raise r.error("missing model key", "model.name")
    return ModelChoice(name=r.text(table["name"], "model.name"),
                       **r.numbers(table, MODEL_KEYS, "model."))


def _road(r: Reader, value: Any) -> Any:
    if not isinstance(value, dict):
        raise r.error("must be a table", "road", value)
    kind = value.get("type", "flat")
    if kind not in ROAD_KEYS:
        raise r.error(f"unknown road type (expected {', '.join(ROAD_KEYS)})", "road.type",
                      kind)
    table = r.table({k: v for k, v in value.items() if k != "type"}, "road", ROAD_KEYS[kind])
    if kind == "course":
        return read_course_table(r, table)
    numbers = r.numbers(table, ROAD_KEYS[kind], "road.")
    return {"flat": FlatRoad, "sine": SineRoad, "bends": BendsRoadSpec,
            "straight": StraightRoadSpec, "grade": GradeRoad}[kind](**numbers)


def _environment(r: Reader, value: Any) -> Environment:
    table = r.table(value, "environment", (*ENVIRONMENT_KEYS, "wind"))
    numbers = r.numbers(table, ENVIRONMENT_KEYS, "environment.")
    if "wind" in table:
        constant = [k for k in ("wind_speed_mps", "wind_from_deg") if k in table]
        if constant:
            raise r.error("a wind profile ([environment.wind]) replaces the constant wind",
                          f"environment.{constant[0]}", table[constant[0]])
        wind = read_wind_table(r, table["wind"])
    else:
        wind = Wind.constant(numbers.get("wind_speed_mps", 0.0),
                             numbers.get("wind_from_deg", 0.0))
    return Environment(rho=numbers.get("rho"), wind=wind)


def _rider(r: Reader, value: Any, directory: Path) -> RiderInputs:
    table = r.table(value, "rider", RIDER_KEYS)
    numbers = r.numbers(table, RIDER_NUMBERS, "rider.")
    flags = {name: r.flag(table[name], f"rider.{name}") for name in RIDER_FLAGS
             if name in table}
    power: float | RiderPowerTrace | None = numbers.get("power_w")
    if "power_trace" in table:
        if power is not None:
            raise r.error("a power trace replaces the constant power_w", "rider.power_w",
                          power)
        power = read_power_trace_table(r, table["power_trace"], directory)
    return RiderInputs(power=power, target_speed=numbers.get(
        "target_speed_mps"), pedalling=r.text(table.get("pedalling", "none"),
                                              "rider.pedalling", PEDALLING),
        cda=numbers.get("cda_m2"), crr=numbers.get("crr"),
        cornering_limit_g=numbers.get("cornering_limit_g"), **flags)


def _controllers(r: Reader, value: Any) -> Controllers:
    table = r.table(value, "controllers", ("balance", "follower"))
    follower = r.text(table.get("follower", "none"), "controllers.follower",
                      (*FOLLOWERS, "none"))
    return Controllers(balance=r.flag(table.get("balance", False), "controllers.balance"),
                       follower=FOLLOWERS[follower]() if follower != "none" else None)


def _disturbances(r: Reader, data: dict[str, Any], run: dict[str, float]) -> Disturbances:
    pushes = []
    tables = data.get("push", [])
    if not isinstance(tables, list):
        raise r.error("must be [[push]] tables", "push", tables)
    for k, table in enumerate(tables):
        key = f"push[{k}]"
        r.table(table, key, (*PUSH_KEYS, "body", "at"))
        if "force_n" not in table:
            raise r.error("missing push key", f"{key}.force_n")
        pushes.append(Push(**r.numbers(table, PUSH_KEYS, f"{key}."),
                           body=r.text(table.get("body", "rear_frame"), f"{key}.body"),
                           at=r.text(table.get("at", "body"), f"{key}.at", PUSH_AT)))
    step = data.get("step_steer")
    if step == "paper":
        step = PAPER_STEP_STEER
    elif step is not None:
        table = r.table(step, "step_steer", STEP_KEYS)
        numbers = r.numbers(table, STEP_KEYS, "step_steer.")
        paper = {f.name: getattr(PAPER_STEP_STEER, f.name) for f in fields(StepSteer)}
        step = StepSteer(**{**paper, **numbers})
    return Disturbances(pushes=tuple(pushes), step_steer=step,
                        steer_torque=run.get("steer_torque", 0.0),
                        crank_torque=run.get("crank_torque", 0.0))


# -- writing ---------------------------------------------------------------------------------


def scenario_text(scenario: Any) -> str:
    """The TOML text of a ``Scenario`` (the module docstring's keys)."""
    s = scenario
    model = s.model
    edits = {k: getattr(model, k) for k in MODEL_KEYS if k != "name"}
    lines = toml_lines({"name": s.name or None, "description": s.description or None})
    if all(v is None for v in edits.values()):
        lines += toml_lines({"model": model.name})
    initial = {f.name: getattr(s.initial, f.name) for f in fields(InitialState)}
    lines += toml_lines({
        **initial, "duration": s.duration, "finish_m": s.finish_m, "dt": s.dt,
        "stepper": kind_name(s.stepper),
        "contact": None if contact_tables(s.contact) else kind_name(s.contact),
        "steer_torque": s.disturbances.steer_torque or None,
        "crank_torque": s.disturbances.crank_torque or None,
        "sample_interval": s.sample_interval})
    if any(v is not None for v in edits.values()):
        lines += ["", "[model]", *toml_lines({"name": model.name, **edits}, "model.")]
    lines += ["", "[road]", *toml_lines({"type": kind_name(s.road),
                                         **_road_values(s.road)}, "road.")]
    wind = s.environment.wind
    constant = wind.kind == "constant"
    lines += ["", "[environment]", *toml_lines({
        "rho": s.environment.rho, "wind_speed_mps": wind.speeds[0] if constant else None,
        "wind_from_deg": wind.from_deg[0] if constant else None}, "environment.")]
    if not constant:
        lines += wind_lines(wind)
    rider = s.rider
    trace = rider.power if isinstance(rider.power, RiderPowerTrace) else None
    lines += ["", "[rider]", *toml_lines({
        "power_w": rider.power if trace is None else None,
        "target_speed_mps": rider.target_speed,
        "pedalling": rider.pedalling, "lean": rider.lean, "cda_m2": rider.cda,
        "crr": rider.crr, "gears": rider.gears,
        "cornering_limit_g": rider.cornering_limit_g}, "rider.")]
    if trace is not None:
        lines += power_trace_lines(trace)
    follower = s.controllers.follower
    lines += ["", "[controllers]", *toml_lines({
        "balance": s.controllers.balance,
        "follower": kind_name(follower) if follower is not None else "none"})]
    step = s.disturbances.step_steer
    if step is not None:
        lines += ["", "[step_steer]", *toml_lines({f.name: getattr(step, f.name)
                                                   for f in fields(StepSteer)})]
    for push in s.disturbances.pushes:
        lines += ["", "[[push]]", *toml_lines({f.name: getattr(push, f.name)
                                                for f in fields(Push)}, "push.")]
    lines += contact_tables(s.contact)
    return "\n".join(lines) + "\n"


def _road_values(road: Any) -> dict[str, Any]:
    if isinstance(road, CourseRoadSpec):
        return course_values(road)
    return {f.name: getattr(road, f.name) for f in fields(road)}
