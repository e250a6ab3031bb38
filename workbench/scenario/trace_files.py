"""A rider's power trace read from a file, for a scenario's ``[rider.power_trace] file = ...``.

- a CSV table (``.csv``) with a time column (s, default ``t_s``) and a power column (W,
  default ``power_w``), named by ``time_column`` and ``power_column``; every row must hold
  two numbers (an empty or NaN cell is an error naming the row);
- a ride file the ride readers read (``.fit``, ``.tcx``, ``.gpx``, GoldenCheetah ``.json``;
  ``workbench.recordings.ride_files.read_ride``): its 1 Hz ``power`` column against its
  ``time`` (s from the first record); seconds without a power record count as 0 W (a
  pause), and a ride with no power at all is an error.

A relative path is read from the scenario file's folder.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..core.errors import ModelError
from ..recordings.ride_files import read_ride
from .parts import RiderPowerTrace

RIDE_SUFFIXES = (".fit", ".tcx", ".gpx", ".json")
"""File endings read as ride files (their power column)."""
DEFAULT_TIME_COLUMN = "t_s"
DEFAULT_POWER_COLUMN = "power_w"


def read_power_trace(file: str, directory: Path, *, time_column: str | None = None,
                     power_column: str | None = None, source: str | None = None,
                     key: str = "rider.power_trace") -> RiderPowerTrace:
    """The ``RiderPowerTrace`` of ``file`` (relative to ``directory``), remembering the file
    and column names as given; ModelError naming ``key`` and the file for any problem."""
    path = Path(file) if Path(file).is_absolute() else directory / file
    if not path.is_file():
        raise ModelError("no such power trace file", source=source, field=f"{key}.file",
                         value=file)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        t, p = _csv_columns(path, time_column or DEFAULT_TIME_COLUMN,
                            power_column or DEFAULT_POWER_COLUMN, key, source)
    elif suffix in RIDE_SUFFIXES:
        if time_column is not None or power_column is not None:
            raise ModelError("a ride file's power is its power column: time_column and "
                             "power_column are for CSV files", source=source,
                             field=f"{key}.time_column" if time_column is not None
                             else f"{key}.power_column", value=file)
        frame = read_ride(path).frame
        if frame["power"].isna().all():
            raise ModelError("the ride file has no power", source=source, field=f"{key}.file",
                             value=file)
        t = frame["time"].to_numpy(float)
        p = np.nan_to_num(frame["power"].to_numpy(float), nan=0.0)
    else:
        raise ModelError(f"a power trace file is .csv or a ride file "
                         f"({', '.join(RIDE_SUFFIXES)})", source=source, field=f"{key}.file",
                         value=file)
    try:
        return RiderPowerTrace(t_s=tuple(t.tolist()), power_w=tuple(p.tolist()), file=file,
                               time_column=time_column, power_column=power_column)
    except ModelError as error:
        raise ModelError(f"{error.problem} in {file}", source=source,
                         field=key + (error.field or "").removeprefix("power_trace"),
                         value=error.value) from None


def _csv_columns(path: Path, time_column: str, power_column: str, key: str,
                 source: str | None) -> tuple[np.ndarray, np.ndarray]:
    """The two named columns of a CSV file as floats; ModelError (from ``source``, naming
    the CSV file) for a missing column or the first row that is not two numbers."""
    try:
        table = pd.read_csv(path)
    except (ValueError, OSError, pd.errors.ParserError) as error:
        raise ModelError(f"{path.name} is not a readable CSV file ({error})", source=source,
                         field=f"{key}.file") from None
    columns = []
    for name, which in ((time_column, "time_column"), (power_column, "power_column")):
        if name not in table.columns:
            listed = ", ".join(map(str, table.columns))
            raise ModelError(f"{path.name} has no column {name!r} (columns: {listed})",
                             source=source, field=f"{key}.{which}", value=name)
        values = pd.to_numeric(table[name], errors="coerce").to_numpy(float)
        bad = ~np.isfinite(values)
        if bad.any():
            row = int(np.argmax(bad))
            raise ModelError(f"{path.name}: row {row + 1} of column {name!r} is not a number",
                             source=source, field=f"{key}.{which}",
                             value=table[name].iloc[row])
        columns.append(values)
    return columns[0], columns[1]
