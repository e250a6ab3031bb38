"""06: viewing your own scenario live in the browser, as MuJoCo's ``launch_passive`` does.

Reads a scenario of your own (here ``scenarios/benchmark_sine_road.toml``: the benchmark
bicycle at 5 m/s over a 5 mm sine road, pushed 10 N for 0.1 s at 0.5 s; any
``workbench.Scenario`` will do) and hands it to ``workbench.serve``: the browser workbench
(viser) opens on the menu entry "Your scenario", which runs that scenario through the same
run loop as ``workbench.run(scenario)``, with its road drawn and its push's arrow, at the URL
it prints. Reset re-runs it; the trail, head angle, launch speed (and, for a rider on the
crank power, the power, CdA and wind) sliders edit it; the library's four scenarios stay on
the menu. A plant of your own (``workbench.build_plant`` with your loads), a model name or
file, or an edited ``Model`` serve the same way.

    python examples/06_viewing_your_scenario_live.py [--seconds 60] [--port 8080] [FILE.toml]
"""

from __future__ import annotations

import argparse

import workbench
from workbench.core.paths import SCENARIOS_DIR


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default=str(SCENARIOS_DIR /
                                                           "benchmark_sine_road.toml"),
                        help="scenario file (default scenarios/benchmark_sine_road.toml)")
    parser.add_argument("--seconds", type=float, default=None,
                        help="serve this long (default: until Ctrl-C)")
    parser.add_argument("--port", type=int, default=8080)
    args = parser.parse_args()
    scenario = workbench.Scenario.from_toml(args.scenario)
    view = workbench.serve(scenario, port=args.port, seconds=args.seconds, shared=True)
    shown = view.simulation
    print(f"served {shown.settings.scenario!r} ({scenario.name}) until t = {shown.time:.2f} s "
          f"of simulated time; pushes at {[p.start_s for p in shown.session.rig.pushes]} s")


if __name__ == "__main__":
    main()
