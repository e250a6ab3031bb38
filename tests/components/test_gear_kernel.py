"""The compiled shift (``components.gear_kernel.shift_for``, the road rig's kernel calls it
each step) against its Python original ``GearShifting.shift_for``: fed the same wheel
rates, both choose the same gear on the same step, record the same shifts and keep the
same state to the bit (the policy of ``components.drivetrain``: shift at or ahead of the
85-95 rpm band's edge, only into it, settle 0.5 s)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from workbench.components import gear_kernel as g
from workbench.components.drivetrain import GearShifting


class _Plant:
    """The two things ``GearShifting`` asks of a plant: its step and the gear ratio."""

    def __init__(self) -> None:
        self.dt = 0.005
        self.gear_ratio = 1.0
        self.ratios: list[float] = []

    def set_gear_ratio(self, ratio: float) -> None:
        self.gear_ratio = ratio
        self.ratios.append(ratio)


def _wheel_rates(steps: int, seed: int) -> np.ndarray:
    """Rear wheel rates (rad/s) of a ride that speeds up from 4 to 16 m/s and back on a
    0.34 m wheel, with the jitter of a tyre plant's hub (1 % noise), so that it shifts up
    and down the whole path and sometimes flickers at a band edge."""
    rng = np.random.default_rng(seed)
    t = np.arange(steps) * 0.005
    speed = 10.0 - 6.0 * np.cos(2.0 * math.pi * t / t[-1])
    return speed / 0.34 * (1.0 + 0.01 * rng.standard_normal(steps))


@pytest.mark.parametrize("seed", [0, 1])
def test_compiled_shift_chooses_the_same_gear_every_step(seed: int) -> None:
    """Every step the same gear (index and the plant's ratio), the same cadence and
    filtered cadence rate to the bit; at the end the same shift events (time, gears,
    cadence): more than ten shifts, up and down."""
    python, compiled = GearShifting(), GearShifting()
    plant_a, plant_b = _Plant(), _Plant()
    rates = _wheel_rates(6000, seed)
    python.shift_for(plant_a, float(rates[0]))
    compiled.shift_for(plant_b, float(rates[0]))  # the starting gear: Python's own
    buffer = compiled.kernel_state(plant_b)
    for rate in rates[1:]:
        python.shift_for(plant_a, float(rate))
        g.shift_for(buffer, float(rate))
        if buffer[g.SHIFTED] != 0.0:
            compiled.set_kernel_state(plant_b, buffer)
        assert int(buffer[g.INDEX]) == python.shifter.gear_index
        assert buffer[g.CADENCE] == python.cadence_rpm
        assert buffer[g.RATE] == python.shifter.cadence_rate
        assert buffer[g.RATIOS + int(buffer[g.INDEX])] == plant_a.gear_ratio
    compiled.set_kernel_state(plant_b, buffer)
    events = python.shifter.events
    assert compiled.shifter.events == events
    assert len(events) > 10
    assert {e.to_gear.ratio > e.from_gear.ratio for e in events} == {True, False}
    assert plant_b.ratios == plant_a.ratios and plant_b.gear_ratio == plant_a.gear_ratio
    assert compiled.time == python.time and compiled.gear == python.gear
    assert compiled.kernel_state(plant_b).tolist() == python.kernel_state(plant_a).tolist()

