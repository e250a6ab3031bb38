"""``GearShifting.shift_for`` compiled (numba), for the road rig's one compiled step
(``workbench.control.rig_kernel``): the same automatic shifting policy
(``workbench.components.drivetrain``, a car automatic's in cadence), operation for operation
on the gear table and the shifter's state held as data, so that the same gear is chosen on
the same step.

The buffer (``GearShifting.kernel_state`` packs it, ``set_kernel_state`` unpacks it):
``TIME`` the load's clock (s), ``DT`` the plant's step, ``CADENCE`` the last cadence fed
(rpm), ``INDEX`` the gear's index in the path, ``RATE`` the filtered cadence rate (rpm/s),
``LAST_SHIFT`` the time of the last shift (-inf before one), ``HAS_PREVIOUS``,
``PREVIOUS_TIME`` and ``PREVIOUS_WHEEL`` the rate filter's last sample (time, cadence x
ratio), ``SETTLE``, ``LEAD``, ``TAU`` (s) and ``LOW``, ``HIGH`` (rpm) the policy's, ``COUNT``
the number of gears, ``SHIFTED`` 1.0 when the last update shifted (then ``FROM_INDEX`` the
gear it left), and from ``RATIOS`` on each gear's ratio (chainring / sprocket) in the
path's order. A buffer of ``COUNT`` 0 stands for no gears.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..core.kernel_cache import njit

(TIME, DT, CADENCE, INDEX, RATE, LAST_SHIFT, HAS_PREVIOUS, PREVIOUS_TIME, PREVIOUS_WHEEL,
 SETTLE, LEAD, TAU, LOW, HIGH, COUNT, SHIFTED, FROM_INDEX, RATIOS) = range(18)
"""Entries of the buffer (module docstring); the ratios follow from ``RATIOS`` on."""
RPM = 2.0 * math.pi / 60.0
"""rad/s per rpm (``drivetrain.RPM``)."""


def no_gears() -> NDArray[np.float64]:
    """The buffer of a rig without gears (``COUNT`` 0)."""
    return np.zeros(RATIOS)


@njit(cache=True)
def _distance_from_band(cadence: float, low: float, high: float) -> float:
    """``AutomaticShifter._distance_from_band``: max(low - c, c - high, 0)."""
    below, above = low - cadence, cadence - high
    largest = above if above > below else below
    return 0.0 if not largest > 0.0 else largest


@njit(cache=True)
def shift_for(gears: NDArray[np.float64], wheel_rate: float) -> None:
    """``GearShifting.shift_for`` of a started shifter at the rear wheel rate
    ``wheel_rate`` (rad/s): cadence = wheel rate / ratio / RPM, the rate filter
    (``AutomaticShifter._track_rate``: r += dt / (tau + dt) (r_fd - r) on the cadence in
    wheel-rate terms), the policy's shift (``AutomaticShifter.update``: up at or predicted
    within ``lead_s`` of the top of the band, down likewise, only into the band or nearer
    it, not within ``settle_s`` of the last shift), then the clock advanced by the step.
    Sets ``SHIFTED`` (and ``FROM_INDEX``) when it shifts."""
    time = gears[TIME]
    index = int(gears[INDEX])
    ratio = gears[RATIOS + index]
    cadence = wheel_rate / ratio / RPM
    gears[CADENCE] = cadence
    gears[SHIFTED] = 0.0
    wheel = cadence * ratio
    if gears[HAS_PREVIOUS] != 0.0 and time > gears[PREVIOUS_TIME]:
        step = time - gears[PREVIOUS_TIME]
        rate = (wheel - gears[PREVIOUS_WHEEL]) / step / ratio
        gears[RATE] += step / (gears[TAU] + step) * (rate - gears[RATE])
    gears[HAS_PREVIOUS] = 1.0
    gears[PREVIOUS_TIME], gears[PREVIOUS_WHEEL] = time, wheel
    gears[TIME] = time + gears[DT]
    if time - gears[LAST_SHIFT] < gears[SETTLE]:
        return
    low, high = gears[LOW], gears[HIGH]
    predicted = cadence + gears[RATE] * gears[LEAD]
    if cadence >= high or predicted >= high:
        target = index + 1
    elif cadence <= low or predicted <= low:
        target = index - 1
    else:
        return
    if not 0 <= target < int(gears[COUNT]):
        return
    new_cadence = cadence * ratio / gears[RATIOS + target]
    into_band = low <= new_cadence <= high
    distance = _distance_from_band(cadence, low, high)
    nearer = distance > 0.0 and _distance_from_band(new_cadence, low, high) < distance
    if not (into_band or nearer):
        return
    gears[FROM_INDEX] = index
    gears[INDEX] = target
    gears[LAST_SHIFT] = time
    gears[SHIFTED] = 1.0
