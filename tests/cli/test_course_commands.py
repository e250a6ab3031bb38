"""The timetrial, predict, fit-aero and validate-rides commands (JSON fields, errors)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from workbench.cli import main as cli
from workbench.experiments import time_trial as timetrial
from workbench.reduced.martin_pointmass import RiderBike, steady_speed

FIXTURES = Path(__file__).parent.parent / "fixtures"


def run_json(capsys, argv: list[str]) -> dict:
    assert cli.main(argv) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.slow  # about 28 s (a 3D ride): CI runs it, `pytest -m slow`
def test_timetrial_json_on_the_flat_matches_the_steady_speed(capsys, tmp_path):
    """A 10 km flat time trial at 250 W started at the steady speed averages that speed."""
    rider = RiderBike(mass=80.0, cda=0.30, crr=0.004)
    v = steady_speed(250.0, rider)
    out = run_json(capsys, ["timetrial", "flat_straight_10km", "--power", "250", "--mass", "80",
                            "--cda", "0.30", "--crr", "0.004", "--start-speed", str(v),
                            "--json", "--plot", str(tmp_path / "tt.png")])
    assert set(out) >= {"time_s", "distance_m", "mean_speed_mps"}
    assert out["distance_m"] == pytest.approx(10000.0, abs=1e-6)
    assert out["mean_speed_mps"] == pytest.approx(v, rel=1e-4)
    assert (tmp_path / "tt.png").stat().st_size > 1000


def test_timetrial_wind_and_power_file(capsys):
    base = ["timetrial", str(FIXTURES / "course_track.gpx"), "--mass", "80", "--cda", "0.3",
            "--crr", "0.004", "--json"]
    calm = run_json(capsys, base + ["--power", "250"])
    # the track runs north then east: a north-east wind is a headwind on both legs
    windy = run_json(capsys, base + ["--power", "250", "--wind-speed", "5", "--wind-from", "45"])
    assert windy["time_s"] > calm["time_s"]
    traced = run_json(capsys, base + ["--power-file", str(FIXTURES / "ride.tcx")])
    assert traced["time_s"] > 0 and traced["distance_m"] == pytest.approx(calm["distance_m"])


def test_predict_json_fields(capsys):
    """The fixture TCX ride at 9 m/s and 220 W on the flat: with the CdA that makes 220 W
    the steady power at 9 m/s the prediction matches the actual time closely."""
    rider = RiderBike(mass=80.0, cda=0.30, crr=0.004)
    resist = 9.0 * rider.resistance(9.0)
    cda = 0.30 + (0.976 * 220.0 - resist) / (0.5 * 1.226 * 81.0 * 9.0)
    out = run_json(capsys, ["predict", str(FIXTURES / "ride.tcx"), "--mass", "80", "--cda",
                            f"{cda:.5f}", "--crr", "0.004", "--rho", "1.226", "--json"])
    assert set(out) >= {"predicted_time_s", "actual_time_s", "error_percent"}
    assert abs(out["error_percent"]) < 0.5


def test_fit_aero_json_fields_and_fixed_crr(capsys):
    """The fixture GPX ride climbs 2 % at a steady 8 m/s on 200-209 W (mean 204.5 W over the
    window's eleven 10 s cycles): with Crr 0.004 held, Martin's balance (Chung's virtual
    elevation at constant speed) gives CdA = [(E P - (0.091 + 0.0087 v) v
    - rho F_w v^3 / 2) / (m g) - (Crr + 0.02) v] 2 m g / (rho v^3) = 0.15063 m^2; the fit
    returns it to 1e-3 and echoes the fixed Crr and rho. The window goes 880 m north, so it
    is open (fitted against the altitude)."""
    out = run_json(capsys, ["fit-aero", str(FIXTURES / "ride.gpx"), "--mass", "80",
                            "--segment", "0:110", "--crr", "0.004", "--rho", "1.2", "--json"])
    assert set(out) >= {"cda", "crr", "cda_ci", "crr_ci", "rho", "closed_loop", "windows"}
    assert out["crr"] == 0.004 and out["crr_ci"] is None and out["rho"] == 1.2
    m, g, v, rho, power = 80.0, 9.81, 8.0, 1.2, 204.5
    balance = ((0.976 * power - (0.091 + 0.0087 * v) * v - 0.5 * rho * 0.0044 * v**3) / (m * g)
               - (0.004 + 0.02) * v)
    assert out["cda"] == pytest.approx(balance * 2 * m * g / (rho * v**3), rel=1e-3)
    assert out["cda_ci"][0] < out["cda"] < out["cda_ci"][1]
    assert out["closed_loop"] is False and out["windows"][0]["closed_loop"] is False
    assert out["windows"][0]["end_gap_m"] == pytest.approx(880.0, abs=1.0)


@pytest.mark.parametrize("argv, message", [
    (["timetrial", "no_such_course", "--power", "200", "--mass", "80", "--cda", "0.3",
      "--crr", "0.004"], "no such course"),
    (["timetrial", "/no/such/dir/course.gpx", "--power", "200", "--mass", "80", "--cda", "0.3",
      "--crr", "0.004"], "no such course"),
    (["timetrial", "flat_straight_10km", "--power", "200", "--mass", "-1", "--cda", "0.3",
      "--crr", "0.004"], "mass"),
    (["predict", str(FIXTURES / "ride.tcx"), "--mass", "80"], "--cda"),
    (["fit-aero", str(FIXTURES / "ride.gpx"), "--mass", "80", "--segment", "5"], "START:END"),
    (["fit-aero", str(FIXTURES / "bad_ride_jump.json"), "--mass", "80"], "jump"),
])
def test_bad_command_input_is_one_clear_line(capsys, argv, message):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_model_dart_without_the_3d_plant_is_a_clear_error(capsys, monkeypatch):
    monkeypatch.setattr(timetrial, "dart_available", lambda: False)
    code = cli.main(["timetrial", "flat_straight_10km", "--power", "200", "--mass", "80",
                     "--cda", "0.3", "--crr", "0.004", "--model", "dart"])
    assert code == 2
    assert "3D plant" in capsys.readouterr().err


def synthetic_ride_file(path: Path) -> Path:
    """A GoldenCheetah JSON ride simulated by the point-mass model: hilly 9 km road,
    power varying 120-330 W, CdA 0.30, Crr 0.005, 80 kg, rho 1.2 (written at 1 Hz)."""
    import numpy as np

    from workbench.course.course import Course
    from workbench.reduced.martin_pointmass import PowerTrace, simulate

    d = np.linspace(0.0, 9000.0, 1801)
    course = Course.from_profile(d, 15.0 * np.sin(2 * np.pi * d / 1500.0), smoothing_m=0.0)
    t = np.arange(0.0, 2000.0)
    power = PowerTrace(t, 225.0 + 105.0 * np.sin(2 * np.pi * t / 170.0))
    run = simulate(course, RiderBike(80.0, 0.30, 0.005, rho=1.2), power, start_speed=8.0,
                   rtol=1e-9)
    seconds = np.arange(0.0, np.floor(run.time_s))
    x = np.interp(seconds, run.time, run.distance)
    v = np.interp(seconds, run.time, run.speed)
    p = power.function()
    samples = [{"SECS": float(s), "KM": float(xi) / 1000.0, "WATTS": p(s, 0.0),
                "KPH": float(vi) * 3.6, "ALT": float(course.at(xi).z), "CAD": 90, "TEMP": 15}
               for s, xi, vi in zip(seconds, x, v)]
    path.write_text(json.dumps({"RIDE": {"STARTTIME": "2024/05/01 08:00:00 UTC",
                                         "SAMPLES": samples}}))
    return path


def test_predict_with_fit_recovers_a_synthetic_ride(capsys, tmp_path):
    """Fit CdA and Crr on the first 600 s of a ride the model itself produced, predict the
    rest from its power trace: the held-out time comes back within 0.5 %."""
    ride = synthetic_ride_file(tmp_path / "synthetic.json")
    out = run_json(capsys, ["predict", str(ride), "--mass", "80", "--rho", "1.2",
                            "--fit", "0:600", "--json"])
    assert out["fit"]["cda"] == pytest.approx(0.30, rel=0.03)
    assert out["fit"]["crr"] == pytest.approx(0.005, rel=0.15)
    assert abs(out["error_percent"]) < 0.5
    assert out["parts"][0]["start_s"] == 600.0
