"""The array and table keys of a scenario file: a power trace, a wind profile, a course
given by its points and tyre-parameter changes (``docs/scenarios.md``), read and written.

```toml
[rider.power_trace]            # power against time from the start: t_s, power_w arrays,
t_s = [0.0, 10.0, 20.0]        # or file = "trace.csv" (time_column, power_column) or a
power_w = [200.0, 350.0, 250.0]  # ride file (.fit, .tcx, .gpx, .json: its power column)

[environment.wind]             # a profile over time (t_s) or distance (distance_m)
distance_m = [0.0, 500.0]
speed_mps = [2.0, 6.0]
from_deg = [270.0, 300.0]      # bearing it blows from, 0 north

[road]                         # a course by its points: x_m, y_m (z_m, distance_m), or
type = "course"                # distance_m with elevation_m (a straight course east);
distance_m = [0.0, 200.0]      # smoothing_m, spacing_m
elevation_m = [0.0, 4.0]

[contact]                      # tyres with changes to named TyreParameters fields:
type = "tyre"                  # [contact.tyre] both, [contact.rear] / [contact.front] one
[contact.tyre]                 # (a table naming every field is a tyre of its own)
cornering_stiffness_per_load = 12.0
```
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

from ..components.drag import Wind
from ..components.tyre import tyre_parameters_from_mapping
from .parts import (
    CONTACTS,
    POINT_KEYS,
    TYRE_FIELDS,
    TYRE_TABLES,
    Contact,
    CourseRoadSpec,
    RiderPowerTrace,
    RollingContact,
    TyreContact,
    tyre_changes,
)
from .series import check_same_length
from .toml_values import Reader, toml_lines
from .trace_files import read_power_trace

POWER_TRACE_KEYS = ("t_s", "power_w", "file", "time_column", "power_column")
WIND_KEYS = {"t_s": "start_time_s", "distance_m": "course_distance_m",
             "speed_mps": "wind_speed_mps", "from_deg": "bearing_deg"}
POINT_QUANTITIES = {"distance_m": "course_distance_m", "x_m": "ground_position_m",
                    "y_m": "ground_position_m", "z_m": "elevation_m",
                    "elevation_m": "elevation_m"}
COURSE_KEYS = {"file": None, "start_m": "course_distance_m",
               **{name: None for name in POINT_KEYS},
               "smoothing_m": "course_distance_m", "spacing_m": "course_distance_m"}
CONTACT_KEYS = ("type", *TYRE_TABLES.values())
WHEEL_FIELDS = {table: name for name, table in TYRE_TABLES.items()}

# -- reading -------------------------------------------------------------------------------


def read_power_trace_table(r: Reader, value: Any, directory: Path) -> RiderPowerTrace:
    """``[rider.power_trace]``: inline ``t_s`` and ``power_w`` arrays, or a ``file``."""
    key = "rider.power_trace"
    table = r.table(value, key, POWER_TRACE_KEYS)
    if "file" in table:
        inline = [name for name in ("t_s", "power_w") if name in table]
        if inline:
            raise r.error("a power trace is a file or inline arrays, not both",
                          f"{key}.{inline[0]}")
        columns = {name: r.text(table[name], f"{key}.{name}")
                   for name in ("time_column", "power_column") if name in table}
        return read_power_trace(r.text(table["file"], f"{key}.file"), directory,
                                source=r.source or None, key=key, **columns)
    for name in ("t_s", "power_w"):
        if name not in table:
            raise r.error("a power trace needs t_s and power_w arrays (or a file)",
                          f"{key}.{name}")
    for name in ("time_column", "power_column"):
        if name in table:
            raise r.error("column names are for a power trace file", f"{key}.{name}",
                          table[name])
    t = r.array(table["t_s"], f"{key}.t_s", "start_time_s", increasing=True)
    p = r.array(table["power_w"], f"{key}.power_w", "power_w")
    r.made(check_same_length, arrays={f"{key}.t_s": t, f"{key}.power_w": p})
    return r.made(RiderPowerTrace, t_s=t, power_w=p)


def read_wind_table(r: Reader, value: Any) -> Wind:
    """``[environment.wind]``: speed and direction over time or distance."""
    key = "environment.wind"
    table = r.table(value, key, WIND_KEYS)
    over = [name for name in ("t_s", "distance_m") if name in table]
    if len(over) != 1:
        raise r.error("a wind profile is over time (t_s) or distance (distance_m): give one",
                      f"{key}.{over[1] if over else 't_s'}")
    for name in ("speed_mps", "from_deg"):
        if name not in table:
            raise r.error("missing wind profile key", f"{key}.{name}")
    arrays = {name: r.array(table[name], f"{key}.{name}", WIND_KEYS[name],
                            increasing=name == over[0]) for name in (*over, "speed_mps",
                                                                     "from_deg")}
    r.made(check_same_length, arrays={f"{key}.{name}": values
                                      for name, values in arrays.items()})
    return r.made(Wind, kind="time" if over[0] == "t_s" else "distance",
                  points=arrays[over[0]], speeds=arrays["speed_mps"],
                  from_deg=arrays["from_deg"])


def read_course_table(r: Reader, table: dict[str, Any]) -> CourseRoadSpec:
    """``[road] type = "course"``: a ``file`` or inline points (``POINT_KEYS``)."""
    numbers = r.numbers(table, COURSE_KEYS, "road.")
    if numbers.get("spacing_m", 1.0) <= 0.0:
        raise r.error("must be a positive number of metres", "road.spacing_m",
                      numbers["spacing_m"])
    points = {name: r.array(table[name], f"road.{name}", POINT_QUANTITIES[name],
                            increasing=name == "distance_m")
              for name in POINT_KEYS if name in table}
    file = r.text(table["file"], "road.file") if "file" in table else None
    spec = r.made(CourseRoadSpec, file=file, **points, **numbers)
    if file is not None:
        return spec
    return replace(spec, course=spec.inline_course(r.source))


def read_contact(r: Reader, value: Any) -> Contact:
    """``contact = "rolling"`` / ``"tyre"``, or a ``[contact]`` table with tyre changes."""
    if isinstance(value, str) or not isinstance(value, dict):
        return CONTACTS[r.text(value, "contact", CONTACTS)]()
    table = r.table(value, "contact", CONTACT_KEYS)
    kind = r.text(table.get("type", "tyre"), "contact.type", CONTACTS)
    tables = {name: table[name] for name in TYRE_TABLES.values() if name in table}
    if kind == "rolling":
        if tables:
            raise r.error("tyre changes need type = \"tyre\"", f"contact.{next(iter(tables))}")
        return RollingContact()
    values: dict[str, Any] = {}
    for name, sub in tables.items():
        key = f"contact.{name}"
        if not isinstance(sub, dict):
            raise r.error("must be a table of tyre parameters", key, sub)
        changes = tyre_changes(sub, key, source=r.source or None)
        if name != "tyre" and set(sub) == set(TYRE_FIELDS):
            values[name] = tyre_parameters_from_mapping(sub, source=r.source or None,
                                                        prefix=key)
        else:
            values[WHEEL_FIELDS[name]] = changes
    return r.made(TyreContact, **values)


# -- writing -------------------------------------------------------------------------------


def power_trace_lines(trace: RiderPowerTrace) -> list[str]:
    """The ``[rider.power_trace]`` table: the file and its columns, else the samples."""
    if trace.file is not None:
        values = {"file": trace.file, "time_column": trace.time_column,
                  "power_column": trace.power_column}
    else:
        values = {"t_s": trace.t_s, "power_w": trace.power_w}
    return ["", "[rider.power_trace]", *toml_lines(values, "rider.power_trace.")]


def wind_lines(wind: Wind) -> list[str]:
    """The ``[environment.wind]`` table of a profile."""
    over = "t_s" if wind.kind == "time" else "distance_m"
    return ["", "[environment.wind]", *toml_lines({over: tuple(wind.points),
                                                   "speed_mps": tuple(wind.speeds),
                                                   "from_deg": tuple(wind.from_deg)},
                                                  "environment.wind.")]


def course_values(road: CourseRoadSpec) -> dict[str, Any]:
    """The ``[road]`` keys of a course road: its file, or its points."""
    return {"file": road.file, "start_m": road.start_m,
            **{name: getattr(road, name) for name in POINT_KEYS},
            "smoothing_m": road.smoothing_m, "spacing_m": road.spacing_m}


def contact_tables(contact: Contact) -> list[str]:
    """The ``[contact]`` tables of tyres with changes or given tyres (empty otherwise: the
    top-level ``contact`` string says it)."""
    if not isinstance(contact, TyreContact) or contact == TyreContact():
        return []
    lines = ["", "[contact]", 'type = "tyre"']
    for name, table in TYRE_TABLES.items():
        wheel = getattr(contact, table, None) if table != "tyre" else None
        values = wheel.as_dict() if wheel is not None else dict(getattr(contact, name))
        if values:
            lines += ["", f"[contact.{table}]", *toml_lines(values, f"contact.{table}.")]
    return lines
