"""Checks on every number and file a user gives: the bottom layer (it imports only ``errors``).

Each kind of number has one entry in ``QUANTITIES``: the range it must lie in (outside it,
``ModelError`` names the field or flag, the value and the range) and the range it usually
lies in (outside that, a ``UnusualValueWarning`` says so, and the run goes on). The readers of
model, rider, scenario, course and ride files and the command line's flags
(``workbench.cli.flags``) all check through ``check_quantity``; ``docs/inputs.md`` lists
the table.

A number must be a real number: a TOML or JSON boolean (``mB = true``) or a string
(``mB = "5"``) is refused, not read as 1 or 5; and it must be finite and no larger in size
than ``MAX_MAGNITUDE``, so that squares and determinants of it cannot overflow.

Files are size-checked before they are read whole (``check_input_file``) and text files
decoded strictly as UTF-8 (``read_text``): a binary or wrongly encoded file is one line of
error, not a ``UnicodeDecodeError``.
"""

from __future__ import annotations

import math
import numbers
import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .errors import ModelError

MAX_MAGNITUDE = 1e12
"""Largest size of any number read from a file or flag. No quantity of a bicycle in SI units
comes near it (the stiffest, a 'stiff' tyre's 1e8 N/m); beyond it a number is a typo, and its
square (1e24) is still far from overflowing a float."""

MAX_INPUT_FILE_BYTES = 200 * 1024 * 1024
"""Largest input file read (200 MiB): a day-long 1 Hz ride is under 30 MB as GPX, so a bigger
file is not a ride or course, and reading it whole would take gigabytes of memory."""

MAX_STEPS = 100_000_000
"""Most time steps one plant run may take (duration / dt): about two hours of computing."""


class UnusualValueWarning(UserWarning):
    """A number inside its allowed range but outside the range it usually lies in."""


@dataclass(frozen=True)
class Quantity:
    """The allowed range [low, high] (ends excluded where ``open_low``/``open_high``), the
    usual range (warned outside), the unit and what the number is."""

    low: float
    high: float
    unit: str
    what: str
    usual_low: float | None = None
    usual_high: float | None = None
    open_low: bool = False
    open_high: bool = False
    integer: bool = False

    def describe(self) -> str:
        """The allowed range in words, e.g. ``positive and at most 1000 kg``."""
        unit = f" {self.unit}" if self.unit else ""
        if self.open_low and self.open_high:
            return f"strictly between {self.low:g} and {self.high:g}{unit}"
        if self.open_low:
            low = "positive" if self.low == 0 else f"greater than {self.low:g}{unit}"
            return f"{low} and at most {self.high:g}{unit}"
        if self.open_high:
            return f"at least {self.low:g}{unit} and less than {self.high:g}{unit}"
        return f"between {self.low:g} and {self.high:g}{unit}"

    def interval(self) -> str:
        """The allowed range as text, e.g. ``(0, 1000] kg``."""
        text = (f"{'(' if self.open_low else '['}{self.low:g}, {self.high:g}"
                f"{')' if self.open_high else ']'}")
        return f"{text} {self.unit}".rstrip()

    def allows(self, number: float) -> bool:
        above = number > self.low if self.open_low else number >= self.low
        below = number < self.high if self.open_high else number <= self.high
        return above and below

    def usual(self, number: float) -> bool:
        return ((self.usual_low is None or number >= self.usual_low)
                and (self.usual_high is None or number <= self.usual_high))


Q = Quantity
QUANTITIES: dict[str, Quantity] = {
    # bicycle and rider
    "trail_m": Q(-0.5, 0.5, "m", "trail", -0.05, 0.2),
    "head_angle_deg": Q(0.0, 90.0, "deg", "head angle", 55.0, 80.0, open_low=True,
                        open_high=True),
    "steer_tilt_rad": Q(-math.pi / 2, math.pi / 2, "rad", "steer-axis tilt", open_low=True,
                        open_high=True),
    "wheelbase_m": Q(0.0, 5.0, "m", "wheelbase", 0.6, 2.0, open_low=True),
    "wheel_radius_m": Q(0.0, 2.0, "m", "wheel radius", 0.1, 0.8, open_low=True),
    "fork_offset_m": Q(-1.0, 1.0, "m", "fork offset", -0.05, 0.15),
    "position_m": Q(-10.0, 10.0, "m", "position on the bicycle"),
    "size_m": Q(0.0, 10.0, "m", "size of a body", open_low=True),
    "body_mass_kg": Q(0.0, 1000.0, "kg", "mass of a body", open_low=True),
    "inertia_kgm2": Q(-1000.0, 1000.0, "kg m^2", "moment or product of inertia"),
    "gravity_mps2": Q(0.0, 100.0, "m/s^2", "gravity", 9.7, 9.9, open_low=True),
    "total_mass_kg": Q(20.0, 300.0, "kg", "mass of rider and bicycle", 40.0, 150.0),
    "rider_mass_kg": Q(30.0, 200.0, "kg", "rider's body mass", 40.0, 120.0),
    "rider_height_m": Q(1.2, 2.3, "m", "rider's stature", 1.45, 2.05),
    # riding
    "power_w": Q(0.0, 3000.0, "W", "power", None, 1500.0),
    "critical_power_w": Q(0.0, 2000.0, "W", "critical power", 100.0, 500.0, open_low=True),
    "wprime_j": Q(0.0, 200000.0, "J", "W' (work capacity above critical power)", 5000.0,
                  50000.0),
    "max_power_w": Q(0.0, 3000.0, "W", "most power at any moment", None, 1500.0,
                     open_low=True),
    "top_gear_speed_mps": Q(0.0, 40.0, "m/s", "speed at the optimal cadence in the top gear",
                            8.0, 25.0, open_low=True),
    "grid_spacing_m": Q(0.5, 1000.0, "m", "collocation grid spacing", 2.0, 50.0),
    "cadence_rpm": Q(20.0, 200.0, "rpm", "cadence", 50.0, 130.0),
    "cda_m2": Q(0.05, 1.5, "m^2", "drag area CdA", 0.15, 0.6),
    "crr": Q(0.0, 0.05, "", "rolling-resistance coefficient", 0.001, 0.015),
    "rho_kgm3": Q(0.5, 1.6, "kg/m^3", "air density", 0.9, 1.35),
    "wind_speed_mps": Q(0.0, 40.0, "m/s", "wind speed", None, 15.0),
    "bearing_deg": Q(-360.0, 360.0, "deg", "compass bearing"),
    "start_speed_mps": Q(0.0, 30.0, "m/s", "start speed of the point-mass model", None, 20.0),
    "plant_speed_mps": Q(3.0, 30.0, "m/s", "speed of the 3D plant (its controllers are "
                         "checked from 3 to 16 m/s)", None, 16.0),
    "lateral_g": Q(0.0, 3.0, "g", "cornering limit (lateral acceleration)", 0.2, 1.2,
                   open_low=True),
    "grade": Q(-0.25, 0.25, "", "road gradient (0.09 is 9 %)"),
    "step_steer_deg": Q(0.0, 30.0, "deg", "steer step", None, 10.0, open_low=True),
    "eigen_speed_mps": Q(-100.0, 100.0, "m/s", "speed of the linear model"),
    # runs
    "duration_s": Q(0.0, 86400.0, "s", "simulated time", None, 3600.0, open_low=True),
    "time_step_s": Q(1e-5, 0.05, "s", "time step", None, 0.01),
    "tyre_time_step_s": Q(1e-5, 0.02, "s", "time step on tyres (their vertical mode needs "
                          "short steps)"),
    "sample_interval_s": Q(0.0, 3600.0, "s", "sample interval", open_low=True),
    "start_time_s": Q(0.0, 86400.0, "s", "start time"),
    "scenario_speed_mps": Q(-30.0, 30.0, "m/s", "initial speed", None, 16.0),
    "lean_rad": Q(-math.pi / 2, math.pi / 2, "rad", "initial roll or steer angle",
                  open_low=True, open_high=True),
    "rate_radps": Q(-100.0, 100.0, "rad/s", "initial roll or steer rate"),
    "torque_nm": Q(-1000.0, 1000.0, "N m", "joint torque"),
    "force_n": Q(-10000.0, 10000.0, "N", "push force", -1000.0, 1000.0),
    "ground_position_m": Q(-1e7, 1e7, "m", "position on the ground"),
    "elevation_m": Q(-1000.0, 10000.0, "m", "elevation"),
    "amplitude_m": Q(0.0, 1.0, "m", "road amplitude"),
    "wavelength_m": Q(0.0, 10000.0, "m", "road wavelength", open_low=True),
    "phase_rad": Q(-1000.0, 1000.0, "rad", "road phase"),
    "course_distance_m": Q(0.0, 1e7, "m", "distance along a course"),
    # the browser workbench
    "port": Q(1, 65535, "", "TCP port", integer=True),
    "serve_seconds": Q(0.0, 1e9, "s", "time to serve"),
    "max_sessions": Q(1, 1000, "", "concurrent simulations", None, 64, integer=True),
    "lap": Q(1, 100000, "", "lap number (1-based)", integer=True),
    "jobs": Q(1, 1024, "", "worker processes", None, 64, integer=True),
}
"""Every kind of number the workbench reads, by name (see the module docstring)."""


def _real(value: Any, *, source: str | None, field: str) -> float:
    """``value`` as a float if it is a finite real number (not a boolean, not text)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        kind = ("a boolean" if isinstance(value, bool) or type(value).__name__ in ("bool_", "bool")
                else "text" if isinstance(value, str) else type(value).__name__)
        raise ModelError(f"must be a number, not {kind}", source=source, field=field,
                         value=value)
    number = float(value)
    if not math.isfinite(number):
        raise ModelError("must be finite (not NaN or infinity)", source=source, field=field,
                         value=value)
    return number


def check_finite(value: Any, *, source: str | None, field: str) -> float:
    """``value`` as a float if it is a real number (not a boolean, not text), finite and no
    larger in size than ``MAX_MAGNITUDE``; else ModelError naming the field."""
    number = _real(value, source=source, field=field)
    if abs(number) > MAX_MAGNITUDE:
        raise ModelError(f"is too large (more than {MAX_MAGNITUDE:g} in size)", source=source,
                         field=field, value=value)
    return number


def check_positive(value: Any, *, source: str | None, field: str) -> float:
    """``value`` if it is a finite number greater than zero (``check_finite``), else
    ModelError."""
    number = check_finite(value, source=source, field=field)
    if number <= 0.0:
        raise ModelError("must be positive", source=source, field=field, value=value)
    return number


def check_quantity(value: Any, quantity: str, *, source: str | None, field: str,
                   warn: bool = True) -> float:
    """``value`` checked against ``QUANTITIES[quantity]``: a finite number in the allowed
    range (else ModelError naming the field, the value and the range), warned with
    ``UnusualValueWarning`` outside the usual range (unless ``warn`` is False: for numbers
    computed from inputs already checked). Integer quantities return an int."""
    q = QUANTITIES[quantity]
    number = _real(value, source=source, field=field)
    if q.integer and number != int(number):
        raise ModelError(f"must be a whole number {q.describe()}", source=source,
                         field=field, value=value)
    if not q.allows(number):
        raise ModelError(f"must be {q.describe()} ({q.what})", source=source,
                         field=field, value=value)
    if warn and not q.usual(number):
        low = "" if q.usual_low is None else f"{q.usual_low:g}"
        high = "" if q.usual_high is None else f"{q.usual_high:g}"
        usual = (f"{low}..{high}" if low and high else f"at least {low}" if low
                 else f"at most {high}")
        where = f"{source}: " if source else ""
        warnings.warn(f"{where}{field} = {number:g} {q.unit}".rstrip()
                      + f" is unusual for a {q.what} (usually {usual} {q.unit}".rstrip()
                      + "); going on", UnusualValueWarning, stacklevel=2)
    return int(number) if q.integer else number


def check_steps(duration: float, dt: float, *, source: str | None, field: str) -> int:
    """The number of steps of a run of ``duration`` s at ``dt`` s, ModelError above
    ``MAX_STEPS``."""
    steps = duration / dt
    if steps > MAX_STEPS:
        raise ModelError(f"{duration:g} s at dt = {dt:g} s is {steps:.3g} steps, more than "
                         f"the {MAX_STEPS:.0e} one run may take: shorten it or take a longer "
                         "step", source=source, field=field, value=duration)
    return int(round(steps))


def check_input_file(path: str | Path, *, what: str = "file") -> Path:
    """``path`` if it is a regular file of at most ``MAX_INPUT_FILE_BYTES``, else ModelError
    (checked before anything reads it whole)."""
    p = Path(path)
    if not p.exists():
        raise ModelError(f"no such {what}", source=str(p))
    if not p.is_file():
        raise ModelError(f"not a regular file (a folder or a device?); expected a {what}",
                         source=str(p))
    size = p.stat().st_size
    if size > MAX_INPUT_FILE_BYTES:
        raise ModelError(f"the file is {size / 2**20:.0f} MiB, more than the "
                         f"{MAX_INPUT_FILE_BYTES / 2**20:.0f} MiB an input file may be: "
                         f"not a {what}", source=str(p), field="size", value=size)
    return p


def read_text(path: str | Path, *, what: str = "file") -> str:
    """The file decoded as UTF-8 (a leading byte-order mark dropped), size-checked first;
    ModelError for a binary or otherwise non-UTF-8 file."""
    p = check_input_file(path, what=what)
    data = p.read_bytes()
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise ModelError(f"not UTF-8 text (byte 0x{data[error.start]:02x} at offset "
                         f"{error.start}): is it a binary file?", source=str(p)) from None


def check_output_file(path: str | Path, *, suffixes: tuple[str, ...] | None = None,
                      field: str) -> Path:
    """``path`` if a file can be written there: its folder exists and is writable, it is not
    a folder itself, and (with ``suffixes``) it ends in one of them; else ModelError naming
    ``field``. Checked before any computation, so that a long run does not end in a failed
    write."""
    text = str(path)
    p = Path(text)
    if not text.strip():
        raise ModelError("needs a file name", field=field, value=text)
    if p.is_dir():
        raise ModelError("is a folder; give a file name", field=field, value=text)
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise ModelError(f"must end in {', '.join(suffixes)}", field=field, value=text)
    folder = p.parent
    if not folder.is_dir():
        raise ModelError(f"the folder {str(folder)!r} does not exist", field=field, value=text)
    if not os.access(folder, os.W_OK | os.X_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise ModelError("cannot be written (no permission)", field=field, value=text)
    return p
