"""06: viewing your own plant live in the browser, as MuJoCo's ``launch_passive`` does.

Builds a plant of your own (here the benchmark bicycle with a 10 N push at t = 2 s, as in
example 02) and hands it to ``workbench.serve``: the browser workbench (viser) draws it live,
with its sliders, plots and eigenvalues, at the URL it prints. The first run is your plant
with your loads; the workbench launches it at its launch speed and roll rate, and a restart
builds a fresh plant of the same model. A model name or file, an edited ``Model`` or a
scenario file (``workbench.Scenario.from_toml("scenarios/benchmark_push.toml")``)
serve the same way.

    python examples/06_viewing_your_scenario_live.py [--seconds 60] [--port 8080]
"""

from __future__ import annotations

import argparse

import workbench
from workbench.loads.timed import LateralPush


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=None,
                        help="serve this long (default: until Ctrl-C)")
    parser.add_argument("--port", type=int, default=8080)
    args = parser.parse_args()
    plant = workbench.build_plant("benchmark", dt=0.001)
    plant.add_load(LateralPush(force_n=10.0, start_s=2.0, duration_s=0.1))
    view = workbench.serve(plant, port=args.port, seconds=args.seconds)
    print(f"served until t = {view.simulation.plant.time:.2f} s of simulated time; "
          f"the plant shown was yours: {view.simulation.plant is plant}")


if __name__ == "__main__":
    main()
