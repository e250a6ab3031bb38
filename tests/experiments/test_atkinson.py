"""Atkinson, Peacock & Passfield (2007, J Sports Sci 25:1001) on the Martin 1998 model.

Their experiment: a rider of 70 kg on a 10 kg bicycle rides at a constant 289 W, or varies
it by +-10 % with the terrain (318 W up or into the wind, 260 W down or with it), on
(i) 10 km of alternating 1 km sections at +10 % and -10 % gradient: 126 s saved; and
(ii) 40 km of alternating 5 km sections of 4.4 m/s headwind and tailwind (Swain 1997's
courses): 51 s saved. This is a fixed power schedule, not the W'-constrained optimum of
``workbench pace``. Their third case, the "standard" 40 km of Jeukendrup & Martin (2001),
is not described in enough detail to rebuild and is not reproduced.

Assumed here (the abstract gives only the masses): CdA 0.25 m^2 (a rider on aero bars),
Crr 0.0032, Martin et al. 1998's published E_c, F_w, wheel inertia and radius, air density
1.226 kg/m^3, a rolling start at 8 m/s, the hilly course starting with a climb and the windy
one with a headwind. The windy saving moves with CdA (43 s at 0.22 m^2, 55 s at 0.30 m^2);
the hilly one hardly (docs/pacing.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from workbench.course.builders import out_and_back_course
from workbench.course.course import Course
from workbench.reduced.martin_pointmass import (
    PowerProfile,
    RiderBike,
    SteadyWind,
    simulate,
    steady_speed,
)

RIDER = RiderBike(mass=80.0, cda=0.25, crr=0.0032)
CONSTANT_W, UP_W, DOWN_W = 289.0, 318.0, 260.0
TOLERANCE = 0.15
"""Issue 16: within 15 % of the published saving."""


def hilly_course() -> Course:
    """10 km: 1 km sections at +10 % and -10 % in turn, climbing first (5 m samples)."""
    d = np.arange(0.0, 10000.0 + 1.0, 5.0)
    z = np.interp(d, np.arange(0.0, 10001.0, 1000.0), [0.0, 100.0] * 5 + [0.0])
    return Course.from_profile(d, z, name="Atkinson hilly 10 km", smoothing_m=0.0)


def windy_course() -> Course:
    """40 km flat out and back: 5 km legs heading east then west in turn (5 m samples)."""
    return out_and_back_course(40000.0, 5000.0, 5.0, name="Atkinson windy 40 km")


def schedule(course: Course, hard: np.ndarray) -> PowerProfile:
    """UP_W where ``hard`` (per course sample), DOWN_W elsewhere."""
    return PowerProfile(course.distance, np.where(hard, UP_W, DOWN_W))


def test_hilly_course_section_by_section_at_steady_speed():
    """Each 1 km section ridden from its own steady speed (accelerations instantaneous, as
    in Swain 1997's model, whose courses Atkinson re-used): 289 W against 318/260 W saves
    126 s in Atkinson et al. (2007); here within 15 %."""
    def section_time(power: float, gradient: float) -> float:
        d = np.arange(0.0, 1001.0, 5.0)
        section = Course.from_profile(d, gradient * d, smoothing_m=0.0)
        v0 = steady_speed(power, RIDER, gradient=gradient)
        return simulate(section, RIDER, power, start_speed=v0, rtol=1e-8).time_s

    constant = 5 * (section_time(CONSTANT_W, 0.10) + section_time(CONSTANT_W, -0.10))
    varied = 5 * (section_time(UP_W, 0.10) + section_time(DOWN_W, -0.10))
    assert constant - varied == pytest.approx(126.0, rel=TOLERANCE)
    assert constant - varied == pytest.approx(126.8, abs=0.1)  # docs/pacing.md's figure


def test_hilly_course_ridden_through_saves_less_than_at_steady_speed():
    """Ridden continuously, the rider comes off each descent at about 22 m/s and its
    momentum lifts him some 20 m (v^2 / 2g) up the next climb whatever the power, so the
    +-10 % schedule saves less than section by section: 104 s here (docs/pacing.md), under
    the 126 s of the steady-speed reading and still well over half of it."""
    course = hilly_course()
    constant = simulate(course, RIDER, CONSTANT_W, rtol=1e-6)
    climbing = (np.minimum(course.distance // 1000.0, 9) % 2) == 0
    varied = simulate(course, RIDER, schedule(course, climbing))
    assert constant.finished and varied.finished
    saving = constant.time_s - varied.time_s
    assert 0.6 * 126.0 < saving < 126.0
    assert saving == pytest.approx(103.5, abs=0.1)  # docs/pacing.md's figure
    assert constant.speed.max() > 20.0


def test_windy_course_saves_what_atkinson_reports():
    """40 km with 4.4 m/s of wind from the east: head wind on the eastward legs, tail wind
    on the westward ones (``pointmass.SteadyWind``: headwind W sin(from + heading)). 289 W against
    318 W into the wind and 260 W with it saves 51 s in Atkinson et al. (2007); here within
    15 %, ridden continuously."""
    course = windy_course()
    wind = SteadyWind(4.4, 90.0)
    assert float(wind.headwind(0.0)) == pytest.approx(4.4)
    assert float(wind.headwind(np.pi)) == pytest.approx(-4.4)
    constant = simulate(course, RIDER, CONSTANT_W, wind=wind, rtol=1e-6)
    into_wind = (np.minimum(course.distance // 5000.0, 7) % 2) == 0
    varied = simulate(course, RIDER, schedule(course, into_wind), wind=wind)
    assert constant.finished and varied.finished
    assert constant.time_s - varied.time_s == pytest.approx(51.0, rel=TOLERANCE)
    assert constant.time_s - varied.time_s == pytest.approx(47.2, abs=0.1)  # docs/pacing.md
