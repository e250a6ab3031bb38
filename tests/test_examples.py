"""Every script in examples/ runs (with a short duration) and prints what its docstring says
(issue 11 part 6: the examples never rot).

Each runs in this process (``runpy``, as ``python examples/NAME.py ARGS`` would), so the
package is imported once for all of them.
"""

from __future__ import annotations

import json
import re
import runpy
import socket
import sys
from pathlib import Path

import pytest

from workbench.cli.main import main as cli

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run_example(name: str, argv: list[str], capsys, monkeypatch) -> str:
    """Run ``examples/NAME`` as a script with ``argv``; its standard output."""
    path = EXAMPLES / name
    monkeypatch.setattr(sys, "argv", [str(path), *argv])
    runpy.run_path(str(path), run_name="__main__")
    return capsys.readouterr().out


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_every_example_is_run_here_and_says_what_it_shows():
    """Each numbered example has a docstring and a test below (named by its number)."""
    names = sorted(p.name for p in EXAMPLES.glob("[0-9][0-9]_*.py"))
    assert [n[:2] for n in names] == ["01", "02", "03", "04", "05", "06"]
    tested = {n[len("test_example_"):][:2] for n in globals() if n.startswith("test_example_")}
    assert tested == {n[:2] for n in names}
    for name in names:
        text = (EXAMPLES / name).read_text()
        assert text.startswith(f'"""{name[:2]}: '), name


def test_example_01_eigenvalues(capsys, monkeypatch):
    """At the benchmark's own 80 mm trail the edited model gives Meijaard et al. (2007)
    Table 2's weave 4.2924 m/s and capsize 6.0243 m/s; 100 mm moves both up."""
    out = run_example("01_eigenvalues_of_your_bicycle.py", ["--trail-mm", "80", "100"],
                      capsys, monkeypatch)
    rows = dict(re.findall(r"trail +(\d+) mm: weave ([\d.]+) m/s", out))
    assert "trail    80 mm: weave 4.2924 m/s, capsize 6.0243 m/s" in out
    assert float(rows["100"]) > float(rows["80"])


def test_example_02_push(capsys, monkeypatch):
    """At 5 m/s (self-stable) the 10 N push at 0.5 s leaves the bicycle running, rolled
    well under 1 deg a second in."""
    out = run_example("02_a_scripted_push.py", ["--seconds", "1.0"], capsys, monkeypatch)
    largest = float(re.search(r"status running; largest roll seen ([\d.]+) deg", out)[1])
    assert 0.01 < largest < 1.0


def test_example_03_constant_power_ride(capsys, monkeypatch):
    """200 W from 8 m/s: the ride finishes its half second and speeds up (200 W is more than
    drag and rolling resistance take at 8 m/s)."""
    out = run_example("03_a_constant_power_ride.py", ["--seconds", "0.5"], capsys, monkeypatch)
    assert "200 W for 0.5 s: finished" in out
    start, end = (float(v) for v in re.search(r"speed ([\d.]+) -> ([\d.]+) m/s", out).groups())
    assert start == 8.0 and end > start


def test_example_04_time_trial_matches_the_command(capsys, monkeypatch):
    """The script's time is ``workbench timetrial`` 's for the same rider, to its 0.1 s."""
    out = run_example("04_a_course_time_trial.py", [], capsys, monkeypatch)
    seconds = float(re.search(r"at 300 W in ([\d.]+) s", out)[1])
    assert cli(["timetrial", "undulating_2_5_mile", "--power", "300", "--mass", "80",
                "--cda", "0.37", "--crr", "0.004", "--json"]) == 0
    assert seconds == pytest.approx(json.loads(capsys.readouterr().out)["time_s"], abs=0.05)


def test_example_05_fit_aero(capsys, monkeypatch):
    """The fixture ride's CdA is Martin's power balance at constant speed, 0.15063 m^2
    (derived in tests/cli/test_course_commands.py::test_fit_aero_json_fields_and_fixed_crr)."""
    out = run_example("05_fitting_cda_from_a_ride_file.py", [], capsys, monkeypatch)
    assert float(re.search(r"CdA ([\d.]+) m\^2", out)[1]) == pytest.approx(0.15063, abs=1e-4)


def test_example_06_serve(capsys, monkeypatch):
    """``workbench.serve(scenario)`` opens on "Your scenario", runs the scenario file's own
    run (its 10 N push at 0.5 s, scenarios/benchmark_sine_road.toml) and stops after
    ``--seconds``."""
    out = run_example("06_viewing_your_scenario_live.py",
                      ["--seconds", "1.5", "--port", str(free_port())], capsys, monkeypatch)
    assert "Cycling dynamics workbench: open http://127.0.0.1:" in out
    assert "served 'Your scenario' (benchmark on a sine road)" in out
    assert "pushes at [0.5] s" in out
