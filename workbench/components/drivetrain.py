"""Chainrings, cassette and an automatic shifting policy that keeps cadence in a band.

Beyond the paper (§9 lists "no gears, cadence uncontrolled"; the authors planned a system
"based on a car automatic gearbox"). Kinematics of a chain drive: the rear wheel turns
``chainring / sprocket`` times per crank turn, so cadence = wheel rate x sprocket / chainring
and, rolling without slip on radius r, road speed v = cadence x ratio x r.

Shifting policy (a car automatic's, in cadence instead of engine speed). A car automatic
shifts *before* the engine leaves its band, not after it has been out of it for a while, so:

* **Shift at the edge, or ahead of it.** The shifter moves one gear up as soon as the cadence
  reaches the top of the band (default 85-95 rpm), or is predicted to reach it within
  ``lead_s`` (the time a shift takes, 0.3 s) from its present rate of change; down likewise at
  the bottom. The rate is a first-order filtered (``rate_tau_s``) finite difference of the
  cadence fed to ``update``, taken in wheel-rate terms so a shift's own jump is not a rate.
* **Only into the band.** Such a shift happens only when the new gear's cadence
  (cadence x old ratio / new ratio) lies inside the band: with every step of the gear path no
  wider than the band (53/39 x 11-28: the widest, 19/17 = 1.118, equals 95/85, the band's
  width) there is always a moment, at the latest the edge itself, when it does, so the cadence
  never leaves the band while the gears can follow it. When the cadence is already outside
  (the gears ran out, or a step wider than the band), the older nearer-the-band rule applies:
  shift if the new gear's cadence is nearer the band than the present one.
* **Settle, don't wait.** After a shift no other shift for ``settle_s`` (0.5 s): the
  anti-hunting hysteresis, together with the into-the-band rule (an upshift lands the cadence
  at least a gear step below the top, so near the bottom edge only if the step is as wide as
  the band, and then with the cadence still rising). A cadence flickering at the edge shifts
  once, not back and forth.
* **Start in the band.** ``select_for_wheel_rate`` puts the gear whose cadence at the start is
  nearest the band's middle, inside the band whenever the path's steps are no wider than it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray

from ..core.checks import check_finite
from ..core.errors import ModelError
from . import gear_kernel as g

RPM = 2.0 * math.pi / 60.0
"""rad/s per rpm."""


@dataclass(frozen=True)
class Gear:
    """A chainring and sprocket pair; ``ratio`` = wheel turns per crank turn."""

    chainring: int
    sprocket: int

    @cached_property
    def ratio(self) -> float:
        """chainring / sprocket (worked out once: the shifter reads it several times a
        step)."""
        return self.chainring / self.sprocket

    def __str__(self) -> str:
        return f"{self.chainring}x{self.sprocket}"


def _teeth(values: Any, field_name: str, source: str | None) -> tuple[int, ...]:
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise ModelError("must be a list of tooth counts", source=source, field=field_name,
                         value=values)
    teeth = tuple(values)
    if not teeth or not all(isinstance(t, int) and not isinstance(t, bool) and 8 <= t <= 80
                            for t in teeth):
        raise ModelError("tooth counts must be whole numbers between 8 and 80", source=source,
                         field=field_name, value=list(teeth))
    return teeth


@dataclass(frozen=True)
class Drivetrain:
    """Chainrings and cassette (tooth counts).

    ``gears`` is the shifting path in rising ratio, as electronic groupsets sequence it: up
    the cassette on the smaller ring(s), skipping the ``CROSS_CHAIN_COGS`` smallest cogs
    (cross-chaining), then over to the next ring at the first cog whose ratio is more than
    ``MIN_STEP`` above the last, and up its cassette; so every shift is a real step and front
    shifts happen once on the way.
    """

    chainrings: tuple[int, ...] = (53, 39)
    cassette: tuple[int, ...] = (11, 12, 13, 14, 15, 16, 17, 19, 21, 23, 25, 28)
    source: str | None = field(default=None, compare=False)

    CROSS_CHAIN_COGS = 4
    MIN_STEP = 0.015

    def __post_init__(self) -> None:
        object.__setattr__(self, "chainrings", _teeth(self.chainrings, "chainrings",
                                                      self.source))
        object.__setattr__(self, "cassette", _teeth(self.cassette, "cassette", self.source))

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], *, source: str | None = None
                     ) -> "Drivetrain":
        """From a ``[drivetrain]`` table with ``chainrings`` and ``cassette`` lists."""
        for key in data:
            if key not in ("chainrings", "cassette"):
                raise ModelError("unknown drivetrain field", source=source,
                                 field=f"drivetrain.{key}")
        return cls(chainrings=tuple(data.get("chainrings", (53, 39))),
                   cassette=tuple(data.get("cassette", cls.cassette)), source=source)

    @property
    def gears(self) -> list[Gear]:
        rings = sorted(set(self.chainrings))
        cogs = sorted(set(self.cassette), reverse=True)
        path: list[Gear] = []
        for index, ring in enumerate(rings):
            usable = cogs if index == len(rings) - 1 or len(cogs) <= self.CROSS_CHAIN_COGS \
                else cogs[:-self.CROSS_CHAIN_COGS]
            for cog in usable:
                gear = Gear(ring, cog)
                if not path or gear.ratio > path[-1].ratio * (1.0 + self.MIN_STEP):
                    path.append(gear)
        return path


@dataclass(frozen=True)
class ShiftEvent:
    """A gear change: time (s), from and to gear, and the cadence (rpm) that caused it."""

    time: float
    from_gear: Gear
    to_gear: Gear
    cadence_rpm: float


class AutomaticShifter:
    """Keeps cadence in ``band_rpm`` by shifting one gear at a time (module docstring).

    ``gear_index`` indexes ``drivetrain.gears``; ``events`` records every shift.
    """

    def __init__(self, drivetrain: Drivetrain | None = None,
                 band_rpm: tuple[float, float] = (85.0, 95.0), settle_s: float = 0.5,
                 gear_index: int | None = None, lead_s: float = 0.3,
                 rate_tau_s: float = 0.2) -> None:
        self.drivetrain = drivetrain or Drivetrain()
        self.gears = self.drivetrain.gears
        low = check_finite(band_rpm[0], source=None, field="cadence_band_rpm")
        high = check_finite(band_rpm[1], source=None, field="cadence_band_rpm")
        if not 20.0 <= low < high <= 200.0:
            raise ModelError("cadence band must be low < high within 20-200 rpm",
                             field="cadence_band_rpm", value=list(band_rpm))
        self.band_rpm = (low, high)
        for name, value in (("settle_s", settle_s), ("lead_s", lead_s),
                            ("rate_tau_s", rate_tau_s)):
            if not (math.isfinite(value) and value >= 0.0):
                raise ModelError("must be a finite, non-negative time (s)", field=name,
                                 value=value)
        self.settle_s = float(settle_s)
        self.lead_s = float(lead_s)
        self.rate_tau_s = float(rate_tau_s)
        self.gear_index = len(self.gears) // 2 if gear_index is None else gear_index
        if not 0 <= self.gear_index < len(self.gears):
            raise ModelError("no such gear", field="gear_index", value=gear_index)
        self.events: list[ShiftEvent] = []
        self.cadence_rate = 0.0
        """Filtered rate of change of the cadence (rpm/s) at the present ratio."""
        self._last_shift = -math.inf
        self._previous: tuple[float, float] | None = None  # (time, cadence x ratio)

    @property
    def gear(self) -> Gear:
        return self.gears[self.gear_index]

    @property
    def ratio(self) -> float:
        return self.gear.ratio

    def _distance_from_band(self, cadence: float) -> float:
        low, high = self.band_rpm
        return max(low - cadence, cadence - high, 0.0)

    def select_for_wheel_rate(self, wheel_rate: float) -> Gear:
        """Put the gear whose cadence at this wheel rate (rad/s) is nearest the band middle
        (for a start; no event recorded)."""
        middle = 0.5 * sum(self.band_rpm)
        cadences = [wheel_rate / gear.ratio / RPM for gear in self.gears]
        self.gear_index = min(range(len(self.gears)), key=lambda i: abs(cadences[i] - middle))
        self._previous = None
        self.cadence_rate = 0.0
        return self.gear

    def _track_rate(self, time: float, cadence_rpm: float) -> None:
        ratio = self.gears[self.gear_index].ratio
        wheel = cadence_rpm * ratio  # proportional to the wheel rate: no jump at a shift
        previous = self._previous
        if previous is not None and time > previous[0]:
            step = time - previous[0]
            rate = (wheel - previous[1]) / step / ratio
            self.cadence_rate += step / (self.rate_tau_s + step) * (rate - self.cadence_rate)
        self._previous = (time, wheel)

    def update(self, time: float, cadence_rpm: float) -> bool:
        """Feed the present time (s) and cadence (rpm); shift if the policy says so (module
        docstring). Returns True on a shift (recorded in ``events``)."""
        self._track_rate(time, cadence_rpm)
        if time - self._last_shift < self.settle_s:
            return False
        low, high = self.band_rpm
        predicted = cadence_rpm + self.cadence_rate * self.lead_s
        if cadence_rpm >= high or predicted >= high:
            step = 1
        elif cadence_rpm <= low or predicted <= low:
            step = -1
        else:
            return False
        target = self.gear_index + step
        if not 0 <= target < len(self.gears):
            return False
        new_cadence = cadence_rpm * self.ratio / self.gears[target].ratio
        into_band = low <= new_cadence <= high
        nearer = (self._distance_from_band(cadence_rpm) > 0.0
                  and self._distance_from_band(new_cadence)
                  < self._distance_from_band(cadence_rpm))
        if not (into_band or nearer):
            return False
        self.events.append(ShiftEvent(time=time, from_gear=self.gear,
                                      to_gear=self.gears[target], cadence_rpm=cadence_rpm))
        self.gear_index = target
        self._last_shift = time
        return True

    def pack(self, buffer: NDArray[np.float64]) -> None:
        """The shifter's policy, gear table and state into ``buffer`` (the layout of
        ``gear_kernel``: ``INDEX`` to ``COUNT``, the ratios from ``RATIOS`` on)."""
        previous = self._previous
        low, high = self.band_rpm
        buffer[g.INDEX:g.COUNT + 1] = (
            self.gear_index, self.cadence_rate, self._last_shift, previous is not None,
            *(previous or (0.0, 0.0)), self.settle_s, self.lead_s, self.rate_tau_s, low,
            high, len(self.gears))
        buffer[g.RATIOS:] = [gear.ratio for gear in self.gears]

    def unpack(self, buffer: NDArray[np.float64]) -> None:
        """The state ``gear_kernel.shift_for`` left in ``buffer`` (gear, filtered rate,
        last shift, the rate filter's last sample) back into the shifter; a shift of its
        last update recorded in ``events`` as ``update`` records it."""
        values = buffer.tolist()
        if values[g.SHIFTED] != 0.0:
            self.events.append(ShiftEvent(
                time=values[g.LAST_SHIFT], from_gear=self.gears[int(values[g.FROM_INDEX])],
                to_gear=self.gears[int(values[g.INDEX])], cadence_rpm=values[g.CADENCE]))
        self.gear_index = int(values[g.INDEX])
        self.cadence_rate = values[g.RATE]
        self._last_shift = values[g.LAST_SHIFT]
        self._previous = ((values[g.PREVIOUS_TIME], values[g.PREVIOUS_WHEEL])
                          if values[g.HAS_PREVIOUS] != 0.0 else None)


class GearShifting:
    """The rider's gear changes as a plant load: an ``AutomaticShifter`` (53/39 x 11-28,
    cadence kept in 85-95 rpm) fed the plant's crank rate before every step, setting
    ``plant.set_gear_ratio`` when it shifts. The first call puts the gear nearest the band's
    middle for the present wheel rate. Crank torque comes from
    ``workbench.control.controllers.PowerInput`` (P / omega), so the crank rate has no pedalling
    ripple to average (the pedalling rider's ``rider_load.CrankRateShifting`` averages it over
    a revolution).

    ``time`` is the load's own clock (s, the sum of the steps it saw), so a plant rebuilt in
    place keeps the shifter's settle time consistent.
    """

    def __init__(self, shifter: Any = None) -> None:
        self.shifter = shifter if shifter is not None else AutomaticShifter()
        self.time = 0.0
        self.cadence_rpm = 0.0
        self._started = False

    @property
    def gear(self) -> str:
        """The present gear as chainring x sprocket, e.g. ``53x17``."""
        return str(self.shifter.gear)

    def apply(self, plant: Any) -> None:
        """Feed the crank rate to the shifter; set the plant's gear ratio on a shift."""
        self.shift_for(plant, float(plant.rear_wheel_rate))

    def shift_for(self, plant: Any, wheel_rate: float) -> None:
        """``apply`` at the rear wheel rate ``wheel_rate`` (rad/s, the plant's)."""
        if not self._started:
            self.shifter.select_for_wheel_rate(wheel_rate)
            plant.set_gear_ratio(self.shifter.ratio)
            self._started = True
        self.cadence_rpm = wheel_rate / self.shifter.ratio / RPM
        if self.shifter.update(self.time, self.cadence_rpm):
            plant.set_gear_ratio(self.shifter.ratio)
        self.time += float(plant.dt)

    @property
    def started(self) -> bool:
        """Whether the first ``shift_for`` has put the starting gear."""
        return self._started

    def kernel_state(self, plant: Any) -> NDArray[np.float64]:
        """A started shifter's clock, cadence, policy, gear table and state as the buffer
        of ``gear_kernel.shift_for`` (module docstring there), stepping ``plant``."""
        shifter = self.shifter
        buffer = np.zeros(g.RATIOS + len(shifter.gears))
        buffer[g.TIME], buffer[g.DT], buffer[g.CADENCE] = (self.time, float(plant.dt),
                                                           self.cadence_rpm)
        shifter.pack(buffer)
        return buffer

    def set_kernel_state(self, plant: Any, buffer: NDArray[np.float64]) -> None:
        """After ``gear_kernel.shift_for`` on ``buffer``: its clock, cadence and state
        back (``AutomaticShifter.unpack``), and on a shift the plant's new gear ratio, as
        ``shift_for`` sets it."""
        self.time, self.cadence_rpm = float(buffer[g.TIME]), float(buffer[g.CADENCE])
        self.shifter.unpack(buffer)
        if buffer[g.SHIFTED] != 0.0:
            plant.set_gear_ratio(self.shifter.ratio)
            buffer[g.SHIFTED] = 0.0
