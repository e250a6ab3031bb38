"""The two-level solve of ``pacing.optimal_plan`` (courses over 20 km at 10 m) against the
single 10 m solve, on Atkinson et al.'s (2007) windy 40 km (docs/pacing.md, "Speed").

The rider of tests/experiments/test_atkinson.py (80 kg, CdA 0.25 m^2, Crr 0.0032), CP 289 W,
W' 20 kJ (assumed), Pmax 1.5 CP; 4.4 m/s of wind from the east.
"""

from __future__ import annotations

import pytest

from workbench.course.builders import out_and_back_course
from workbench.course.course import Course
from workbench.experiments.pacing_study import default_limit, pace
from workbench.reduced.martin_pointmass import RiderBike, SteadyWind
from workbench.reduced.wprime import CriticalPower

RIDER = RiderBike(mass=80.0, cda=0.25, crr=0.0032)
PHYSIOLOGY = CriticalPower(289.0, 20000.0)


def windy_course() -> Course:
    """40 km flat out and back: 5 km legs heading east then west in turn (5 m samples)."""
    return out_and_back_course(40000.0, 5000.0, 5.0, name="Atkinson windy 40 km")


@pytest.fixture(scope="module")
def plans():
    course = windy_course()
    wind = SteadyWind(4.4, 90.0)
    return {factor: pace(course, RIDER, PHYSIOLOGY, limit=default_limit(PHYSIOLOGY), wind=wind,
                         coarse_factor=factor) for factor in (4, 1)}


@pytest.mark.slow
def test_two_levels_reach_the_single_solve_plan(plans):
    """docs/pacing.md: the two-level plan (3536.548 s, saving 8.910 s) and the single 10 m
    solve (3536.540 s, 8.918 s) are neighbouring local optima, 0.008 s apart (under 0.02 s
    asserted, 0.2 % of the saving); on the 10 m grid both, W' above -1 J, the p_up/p_down
    overlap under 2 W, and the plan ridden forward within 0.2 % of the optimiser (issue 16)."""
    two, one = plans[4], plans[1]
    assert two.plan.distance.size == one.plan.distance.size == 4001
    assert two.constant_power_w == pytest.approx(294.6, abs=0.1)
    assert two.time_s == pytest.approx(3536.548, abs=0.01)
    assert one.time_s == pytest.approx(3536.540, abs=0.01)
    assert abs(two.time_s - one.time_s) < 0.02
    assert two.saving_s == pytest.approx(8.910, abs=0.01)
    for result in (two, one):
        assert result.wprime_min_j > -1.0
        assert result.skiba_wprime.min() > -1.0
        assert result.plan.overlap_w < 2.0
        assert abs(result.resimulated_time_s - result.time_s) < 0.002 * result.time_s
