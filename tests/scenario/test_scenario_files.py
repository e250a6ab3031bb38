"""Issue 11 part 1, the rest of "a scenario is data": a power trace, a wind profile, a course
given by its points and tyre-parameter changes are keys of the scenario file
(``docs/scenarios.md``), read with every value checked, written back by ``to_toml`` and run
by ``workbench simulate FILE.toml``."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import workbench.scenario.simulation as loop
from workbench.cli.main import main
from workbench.components.drag import Wind
from workbench.components.tyre import TyreParameters
from workbench.core.errors import ModelError
from workbench.course.builders import bends_course
from workbench.recordings.ride_files import read_ride
from workbench.scenario.build import build, road_course, road_surface
from workbench.scenario.parts import (
    TYRE_FIELDS,
    Controllers,
    CourseRoadSpec,
    Environment,
    ModelChoice,
    RiderInputs,
    RiderPowerTrace,
    TyreContact,
)
from workbench.scenario.scenario import Scenario

pytestmark = pytest.mark.filterwarnings(  # ride.tcx: duplicate timestamps, no altitude
    "ignore::workbench.recordings.ride_checks.RideWarning")

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "tests" / "fixtures" / "scenarios"
KINDS = sorted(FIXTURES.glob("*.toml"))
HEAD = 'model = "road59"\nspeed = 6.0\nduration = 0.1\n'


def round_trip(scenario: Scenario) -> Scenario:
    """The scenario read back from its own TOML text, anchored where it was read from."""
    return Scenario.from_text(scenario.to_toml(), source=scenario.source)


@pytest.mark.parametrize("path", KINDS, ids=lambda p: p.stem)
def test_each_kind_round_trips(path):
    """Each fixture (a power trace inline, from a CSV and from a ride file, a wind profile,
    a course profile and points, tyre changes) written back reads as the same scenario."""
    scenario = Scenario.from_toml(path)
    assert round_trip(scenario) == scenario


@pytest.mark.parametrize("path", KINDS, ids=lambda p: p.stem)
def test_workbench_simulate_runs_each_kind(path, capsys):
    """``workbench simulate FILE.toml`` runs each of them (0.3 s) to the end, upright."""
    assert main(["simulate", str(path), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "finished at t = 0.300 s" in out


def test_the_crank_power_follows_the_trace():
    """The power input delivers the trace: P = tau omega equals the trace linearly
    interpolated at the step's start time (the row at t records the step from t - dt), to
    1e-9 W; the CSV file and the inline arrays are the same trace."""
    inline = Scenario.from_toml(FIXTURES / "power_trace_inline.toml")
    csv = Scenario.from_toml(FIXTURES / "power_trace_csv.toml")
    assert csv.rider.power.t_s == inline.rider.power.t_s
    assert csv.rider.power.power_w == inline.rider.power.power_w
    frame = loop.run(inline).frame.iloc[1:]
    expected = np.interp(frame["t"] - inline.dt, inline.rider.power.t_s,
                         inline.rider.power.power_w)
    np.testing.assert_allclose(frame["power"], expected, atol=1e-9)


def test_a_ride_files_power_column_is_the_trace():
    """A ride file's trace is its 1 Hz power against its time (tests/fixtures/ride.tcx)."""
    scenario = Scenario.from_toml(FIXTURES / "power_trace_ride.toml")
    frame = read_ride(ROOT / "tests" / "fixtures" / "ride.tcx").frame
    assert scenario.rider.power.t_s == tuple(frame["time"])
    assert scenario.rider.power.power_w == tuple(frame["power"])
    assert scenario.rider.power(0.5) == pytest.approx(0.5 * (frame["power"][0]
                                                             + frame["power"][1]))


def test_a_tail_wind_profile_reaches_the_drag():
    """The drag load carries the profile (6 m/s from 270 deg at 0.3 s, 3 m/s half way), and a
    tail wind rising to 6 m/s leaves the rider faster at 0.3 s than still air does."""
    scenario = Scenario.from_toml(FIXTURES / "wind_profile.toml")
    rig = build(scenario)
    assert rig.aero.wind.at(0.15, 0.0) == pytest.approx((3.0, 270.0))
    still = Scenario.from_text(scenario.to_toml().replace(
        "[environment.wind]\nt_s = [0.0, 0.3]\nspeed_mps = [0.0, 6.0]\n"
        "from_deg = [270.0, 270.0]\n", ""), source=scenario.source)
    assert still.environment.wind == Wind.constant()
    windy, calm = loop.run(scenario).frame, loop.run(still).frame
    assert windy["speed"].iloc[-1] > calm["speed"].iloc[-1]


def test_an_inline_profile_is_the_road():
    """distance_m and elevation_m make a straight course east: 4 m over 200 m is 2 %, so the
    road stands 2 m high at x = 100 m (the smoothing keeps a steady grade), to 1e-9 m."""
    scenario = Scenario.from_toml(FIXTURES / "course_profile.toml")
    course = road_course(scenario)
    surface = road_surface(scenario, course)
    assert surface.height(100.0, 0.0) == pytest.approx(2.0, abs=1e-9)
    assert course.gradient == pytest.approx(0.02, abs=1e-9)


def test_inline_points_are_the_course():
    """x_m, y_m, z_m: the course runs through the points (150 m east, then 70 sqrt 2 m north-
    east: 248.99 m, the horizontal length between them, to 1e-9) and heads east at the
    start, north-east at the finish."""
    course = road_course(Scenario.from_toml(FIXTURES / "course_points.toml"))
    assert course.length == pytest.approx(150.0 + 70.0 * math.sqrt(2.0), rel=1e-9)
    assert course.heading[0] == pytest.approx(0.0, abs=1e-9)
    assert course.heading[-1] == pytest.approx(math.pi / 4.0, abs=1e-6)


def test_a_course_in_memory_is_written_as_its_points():
    """A ``Course`` built in a script (the 2 km bends course) is written as its resampled
    points and read back as the same course: x, y, z, heading and curvature to 1e-12."""
    course = bends_course()
    scenario = Scenario(model=ModelChoice("road59"), road=CourseRoadSpec(course=course),
                        duration=1.0)
    text = scenario.to_toml()
    assert "x_m = [" in text and "smoothing_m = 0.0" in text
    back = Scenario.from_text(text)
    assert back == scenario
    rebuilt = road_course(back)
    for name in ("distance", "x", "y", "z", "heading", "curvature"):
        np.testing.assert_allclose(getattr(rebuilt, name), getattr(course, name), atol=1e-12)


def test_tyre_changes_reach_the_tyres():
    """[contact.tyre] changes both tyres, [contact.front] one; the rest are the model's."""
    scenario = Scenario.from_toml(FIXTURES / "tyre_changes.toml")
    tyres = build(scenario).tyres.parameters
    default = TyreParameters()
    assert tyres["rear"].cornering_stiffness_per_load == 12.0
    assert tyres["front"].cornering_stiffness_per_load == 12.0
    assert tyres["front"].relaxation_length == 0.3
    assert tyres["rear"].relaxation_length == default.relaxation_length


def test_tyres_given_in_memory_round_trip():
    """A whole ``TyreParameters`` given for one wheel is written as a complete [contact.rear]
    table and read back as that tyre."""
    rear = TyreParameters(cornering_stiffness_per_load=14.0, saturating=True)
    scenario = Scenario(model=ModelChoice("road59"), contact=TyreContact(
        rear=rear, changes={"camber_stiffness_per_load": 0.8}), duration=1.0)
    back = round_trip(scenario)
    assert back == scenario and back.contact.rear == rear


BAD = [
    ("[rider.power_trace]\nt_s = [0.0, 1.0]\npower_w = [100.0, nan]",
     "rider.power_trace.power_w[1]", "nan"),
    ("[rider.power_trace]\nt_s = [0.0, 1.0]\npower_w = [100.0, -5.0]",
     "rider.power_trace.power_w[1]", "-5"),
    ('[rider.power_trace]\nt_s = [0.0, "1"]\npower_w = [100.0, 200.0]',
     "rider.power_trace.t_s[1]", "1"),
    ("[rider.power_trace]\nt_s = [0.0, 1.0, 2.0]\npower_w = [100.0, 200.0]",
     "rider.power_trace.t_s", "3"),
    ("[rider.power_trace]\nt_s = [0.0, 2.0, 1.0]\npower_w = [1.0, 2.0, 3.0]",
     "rider.power_trace.t_s[2]", "1"),
    ("[rider.power_trace]\nt_s = [0.0, 1.0]\npower_w = [1.0, 2.0]\nscale = 2.0",
     "rider.power_trace.scale", "2"),
    ("[rider]\npower_w = 200.0\n[rider.power_trace]\nt_s = [0.0]\npower_w = [1.0]",
     "rider.power_w", "200"),
    ('[rider.power_trace]\nfile = "missing.csv"', "rider.power_trace.file", "missing.csv"),
    ('[rider.power_trace]\nfile = "power_trace.csv"\npower_column = "watts"',
     "rider.power_trace.power_column", "watts"),
    ("[environment.wind]\nt_s = [0.0, 1.0]\ndistance_m = [0.0, 1.0]\nspeed_mps = [1.0, 2.0]"
     "\nfrom_deg = [0.0, 0.0]", "environment.wind.distance_m", ""),
    ("[environment.wind]\nt_s = [0.0, 1.0]\nspeed_mps = [1.0, -2.0]\nfrom_deg = [0.0, 0.0]",
     "environment.wind.speed_mps[1]", "-2"),
    ("[environment.wind]\ndistance_m = [0.0, 0.0]\nspeed_mps = [1.0, 2.0]\n"
     "from_deg = [0.0, 0.0]", "environment.wind.distance_m[1]", "0"),
    ("[environment.wind]\nt_s = [0.0, 1.0]\nspeed_mps = [1.0, 2.0]\nfrom_deg = [0.0]",
     "environment.wind", "(2, 2, 1)"),
    ("[environment]\nwind_speed_mps = 3.0\n[environment.wind]\nt_s = [0.0]\n"
     "speed_mps = [1.0]\nfrom_deg = [0.0]", "environment.wind_speed_mps", "3"),
    ('[road]\ntype = "course"\nx_m = [0.0, 10.0]\ny_m = [0.0]', "road.x_m", "(2, 1)"),
    ('[road]\ntype = "course"\nx_m = [0.0, inf]\ny_m = [0.0, 0.0]', "road.x_m[1]", "inf"),
    ('[road]\ntype = "course"\ndistance_m = [0.0, 5.0]', "road.elevation_m", ""),
    ('[road]\ntype = "course"\nfile = "c.csv"\nx_m = [0.0, 1.0]\ny_m = [0.0, 1.0]',
     "road.file", "c.csv"),
    ('[road]\ntype = "course"\ndistance_m = [0.0, 9.0]\nelevation_m = [0.0, 1.0]\n'
     "spacing_m = 0.0", "road.spacing_m", "0"),
    ("[contact.tyre]\ngrip = 2.0", "contact.tyre.grip", "cornering_stiffness_per_load"),
    ("[contact.rear]\nrelaxation_length = -0.1", "contact.rear.relaxation_length", "-0.1"),
    ('[contact]\ntype = "rolling"\n[contact.tyre]\npeak_friction = 1.1', "contact.tyre", ""),
]


@pytest.mark.parametrize("table, field, value", BAD, ids=[b[1] for b in BAD])
def test_bad_values_name_the_key_and_value(table, field, value):
    """NaN, a negative value, a wrong type, an unknown key, arrays of different lengths, a
    time or distance that does not increase, conflicting keys: one ModelError line naming
    the file, the key and the value (an unknown tyre field lists the valid ones)."""
    with pytest.raises(ModelError) as error:
        Scenario.from_text(f"{HEAD}\n{table}\n", source=str(FIXTURES / "bad.toml"))
    message = str(error.value)
    assert field in message and value in message and "\n" not in message
    assert "bad.toml" in message


def test_a_power_function_still_cannot_be_written():
    """A power given as an arbitrary function has no file form: ``to_toml`` says which key."""
    scenario = Scenario(rider=RiderInputs(power=lambda t, d: 100.0), duration=1.0)
    with pytest.raises(ModelError, match="rider.power_w"):
        scenario.to_toml()


increasing = st.lists(st.floats(0.0, 1000.0, allow_nan=False), min_size=2, max_size=6,
                      unique=True).map(sorted)


@st.composite
def scenarios(draw) -> Scenario:
    """A scenario with a random power trace, wind profile, course profile and tyre changes."""
    t = draw(increasing)
    power = RiderPowerTrace(t_s=tuple(t), power_w=tuple(
        draw(st.lists(st.floats(0.0, 3000.0), min_size=len(t), max_size=len(t)))))
    points = draw(increasing)
    n = len(points)
    wind = Wind(draw(st.sampled_from(["time", "distance"])), tuple(points),
                tuple(draw(st.lists(st.floats(0.0, 40.0), min_size=n, max_size=n))),
                tuple(draw(st.lists(st.floats(-360.0, 360.0), min_size=n, max_size=n))))
    distance = [20.0 * k for k in range(draw(st.integers(2, 6)))]
    elevation = draw(st.lists(st.floats(-5.0, 5.0), min_size=len(distance),
                              max_size=len(distance)))
    names = draw(st.lists(st.sampled_from(["cornering_stiffness_per_load",
                                           "relaxation_length", "peak_friction"]),
                          unique=True, max_size=3))
    changes = {name: draw(st.floats(0.05, 20.0)) for name in names}
    return Scenario(model=ModelChoice("road59"),
                    road=CourseRoadSpec(distance_m=tuple(distance),
                                        elevation_m=tuple(elevation)),
                    environment=Environment(wind=wind), rider=RiderInputs(power=power),
                    controllers=Controllers(balance=True),
                    contact=TyreContact(changes=changes), duration=1.0)


@settings(max_examples=25, deadline=None)
@given(scenarios())
def test_generated_scenarios_round_trip(scenario):
    """Property: ``from_text(s.to_toml()) == s`` for generated scenarios with every new key
    (floats written with ``repr`` come back bit for bit)."""
    assert Scenario.from_text(scenario.to_toml()) == scenario
    assert set(dict(scenario.contact.changes)) <= set(TYRE_FIELDS)
