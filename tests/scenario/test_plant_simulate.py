"""Headless runs: the simulate API, scenario files and the `workbench simulate` command."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from workbench.cli.main import main
from workbench.core.errors import ModelError
from workbench.scenario.build import road_course, road_surface
from workbench.scenario.columns import PLANT_COLUMNS
from workbench.scenario.scenario import Scenario
from workbench.scenario.simulation import run, simulate

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
REQUIRED_COLUMNS = ("t", "roll", "steer", "speed", "kinetic_energy", "potential_energy")

SHORT = """\
model = "benchmark"
speed = 5.0
roll = 0.01
steer = 0.0
roll_rate = 0.0
steer_rate = 0.0
duration = 0.3
dt = 0.002
stepper = "fast"

[[push]]
force_n = 10.0
start_s = 0.1
duration_s = 0.1
body = "rear_frame"
"""


def test_simulate_returns_the_time_series():
    """A run's DataFrame has every column at every step; time advances by dt; energies and
    contact forces are those of the plant (upright at 5 m/s the normal forces carry m g)."""
    result = simulate("benchmark", speed=5.0, duration=0.1, dt=0.001)
    frame = result.frame
    assert tuple(frame.columns) == PLANT_COLUMNS
    assert len(frame) == 101
    assert np.allclose(np.diff(frame["t"]), 0.001)
    weight = frame["rear_normal_force"] + frame["front_normal_force"]
    assert weight.iloc[0] == pytest.approx(94.0 * 9.81, rel=1e-12)
    assert result.status == "finished" and result.reason == ""
    assert frame["kinetic_energy"].iloc[0] == pytest.approx(
        0.5 * 94.0 * 25.0 + 0.5 * (0.12 / 0.09 + 0.28 / 0.35**2) * 25.0, rel=1e-12)


def test_shipped_scenarios_parse():
    """Every example scenario under scenarios/ is a valid scenario file; each is run and its
    comment's claim checked: benchmark_fig4, benchmark_push and benchmark_slow_fall in
    tests/plant/test_plant_nonlinear.py, the other three below."""
    files = sorted(SCENARIOS.glob("*.toml"))
    assert [path.stem for path in files] == [
        "benchmark_fig4", "benchmark_push", "benchmark_sine_road", "benchmark_slow_fall",
        "road59_gusts_on_tyres", "road59_undulating_course"]
    for path in files:
        scenario = Scenario.from_toml(path)
        assert scenario.duration > 0


def test_shipped_gusts_scenario_runs_under_workbench_simulate(tmp_path, capsys):
    """``scenarios/road59_gusts_on_tyres.toml`` (a power trace, a wind profile, a tyre
    change: docs/scenarios.md) under ``workbench simulate``, cut to 1.2 s: it finishes, the
    crank power of each step is the trace's at the step's start (150 W, the ramp to 400 W
    from 0.5 s to 1 s: 274 W at 0.748 s), the stiffer tyres are the model's with the change,
    and the balance controller keeps it within 2 deg of upright in the rising crosswind."""
    path = SCENARIOS / "road59_gusts_on_tyres.toml"
    scenario = Scenario.from_toml(path)
    assert scenario.contact.changes == (("cornering_stiffness_per_load", 12.0),)
    assert scenario.environment.wind.kind != "constant"
    short = tmp_path / "gusts.toml"
    short.write_text(path.read_text().replace("duration = 12.0", "duration = 1.2"))
    out = tmp_path / "gusts.csv"
    assert main(["simulate", str(short), "--out", str(out), "--quiet"]) == 0
    assert "finished" in capsys.readouterr().out
    frame = pd.read_csv(out).set_index("t")
    assert frame.index[-1] == pytest.approx(1.2)
    trace = scenario.rider.power
    for t in (0.5, 0.75, 1.0, 1.2):
        row = frame.iloc[int(np.argmin(np.abs(frame.index - t)))]
        assert row["power"] == pytest.approx(trace(row.name - scenario.dt), rel=1e-9)
    assert trace(0.748) == pytest.approx(274.0)
    assert np.degrees(frame["roll"].abs().max()) < 2.0


def test_shipped_sine_road_scenario_rides_the_corrugation():
    """``scenarios/benchmark_sine_road.toml``: at 5 m/s over the 5 mm, 2 m sine road with a
    10 N push, the benchmark bicycle stays up and rides the road surface: the rear contact's
    height spans the road's +-5 mm and stays on the road's height under it (to 0.05 mm)."""
    scenario = Scenario.from_toml(SCENARIOS / "benchmark_sine_road.toml")
    result = run(scenario)
    frame = result.frame
    assert result.status == "finished" and frame["t"].iloc[-1] == pytest.approx(4.0)
    assert frame["z"].max() == pytest.approx(0.005, abs=1e-4)
    assert frame["z"].min() == pytest.approx(-0.005, abs=1e-4)
    for x, y, z in frame[["x", "y", "z"]].to_numpy()[::40]:
        assert z == pytest.approx(scenario.road.height(x, y), abs=5e-5)
    assert np.degrees(frame["roll"].abs().max()) < 1.0


def test_shipped_road59_course_scenario_starts_onto_the_course():
    """``scenarios/road59_undulating_course.toml`` (20 s; its first 3 s here, the whole run
    takes about a minute): road59 with its rider on the undulating course with 25 N m on the
    crank stays up, its rear contact on the course height (1e-5 m), and speeds up."""
    scenario = Scenario.from_toml(SCENARIOS / "road59_undulating_course.toml")
    result = run(scenario.with_duration(3.0))
    frame = result.frame
    assert result.status == "finished"
    road = road_surface(scenario, road_course(scenario))
    for x, y, z in frame[["x", "y", "z"]].to_numpy()[::10]:
        assert z == pytest.approx(road.height(x, y), abs=1e-5)
    assert frame["speed"].iloc[-1] > frame["speed"].iloc[0]


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_simulate_command_writes_series_and_plot(tmp_path, suffix, capsys):
    """`workbench simulate SCENARIO --out FILE --plot FILE.png` writes the series with at
    least t, roll, steer, speed, kinetic_energy, potential_energy, and a PNG."""
    scenario = tmp_path / "short.toml"
    scenario.write_text(SHORT)
    out, plot = tmp_path / f"run{suffix}", tmp_path / "run.png"
    assert main(["simulate", str(scenario), "--out", str(out), "--plot", str(plot),
                 "--quiet"]) == 0
    frame = pd.read_csv(out) if suffix == ".csv" else pd.read_parquet(out)
    for column in REQUIRED_COLUMNS:
        assert column in frame.columns
    assert frame["t"].iloc[-1] == pytest.approx(0.3)
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "finished" in capsys.readouterr().out


@pytest.mark.parametrize("change, field", [
    ("speed = 5.0", "spede = 5.0"),
    ('stepper = "fast"', 'stepper = "rk4"'),
    ("force_n = 10.0", "force = 10.0"),
    ("duration = 0.3", "duration = -1.0"),
])
def test_bad_scenarios_are_reported_by_key(tmp_path, capsys, change, field):
    """A misspelt key, an unknown stepper, a bad push key or a negative duration is one clear
    line on stderr naming it, exit status 2."""
    scenario = tmp_path / "bad.toml"
    scenario.write_text(SHORT.replace(change, field))
    assert main(["simulate", str(scenario), "--quiet"]) == 2
    error = capsys.readouterr().err
    assert field.split(" ")[0] in error or "rk4" in error


def test_missing_scenario_file_is_a_model_error(tmp_path):
    with pytest.raises(ModelError, match="scenario"):
        Scenario.from_toml(tmp_path / "none.toml")


def test_tyre_mode_run_uses_the_model_tyres():
    """contact="tyre": simulate adds the model's tyre load (workbench.loads.tyres), whose
    vertical forces carry the weight (2 %, averaged over the last 0.5 s) and appear in the
    contact-force columns."""
    result = simulate("benchmark", speed=5.0, duration=1.5, dt=0.001, contact="tyre",
                      sample_interval=0.01)
    assert result.status == "finished"
    late = result.frame[result.frame["t"] > 1.0]
    weight = (late["rear_normal_force"] + late["front_normal_force"]).mean()
    assert weight == pytest.approx(94.0 * 9.81, rel=0.02)
    assert np.isnan(result.frame["rear_normal_force"].iloc[0])


def test_scenario_on_a_course_profile(tmp_path):
    """A [road] type = "course" scenario reads a course file (here a straight 2 % ramp as a
    distance/elevation CSV) and runs on its height profile: the rear contact stays on the
    course height (1e-6 m) and the bicycle slows on the climb."""
    course = tmp_path / "ramp.csv"
    distances = np.arange(0.0, 400.0, 5.0)
    course.write_text("distance,ele\n" + "".join(f"{d},{10.0 + 0.02 * d}\n"
                                                   for d in distances))
    scenario = tmp_path / "ramp.toml"
    scenario.write_text(SHORT.replace("[[push]]", '[road]\ntype = "course"\n'
                                      'file = "ramp.csv"\nstart_m = 50.0\n\n[[push]]')
                        .replace("duration = 0.3", "duration = 1.0"))
    loaded = Scenario.from_toml(scenario)
    result = run(loaded)
    frame = result.frame
    assert result.status == "finished"
    road = road_surface(loaded, road_course(loaded))
    for x, y, z in frame[["x", "y", "z"]].to_numpy()[::50]:
        assert z == pytest.approx(road.height(x, y), abs=1e-6)
    assert frame["z"].iloc[-1] > 0.05
    assert frame["speed"].iloc[-1] < frame["speed"].iloc[0]
