"""``workbench pace COURSE``: the minimum-time power plan under the rider's W' balance."""

from __future__ import annotations

import argparse

from ...core.errors import ModelError
from ...course.course_files import read_course
from ...reduced.martin_pointmass import SteadyWind
from ...reduced.wprime import CriticalPower
from ..flags import checked, number
from ..model_options import model_file, output
from ..ride_options import add_mass_model, print_json, resolve_course_path, rider_from_args


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``pace`` command."""
    parser = subparsers.add_parser(
        "pace", help="optimal pacing over a course under W' balance (CasADi + IPOPT)",
        description="The minimum-time power plan over COURSE (a GPX/TCX/FIT/CSV file or a "
                    "shipped course name) for a rider of critical power --cp and W' --wprime "
                    "(Skiba's W' balance never below zero, 0 <= power <= --pmax), on the "
                    "Martin et al. 1998 point-mass model, against the best constant power "
                    "the same W' allows. The plan is re-simulated forward by the point-mass "
                    "model and, with --model dart, ridden by the 3D plant.")
    parser.add_argument("course", metavar="COURSE")
    parser.add_argument("--cp", type=number("critical_power_w", "--cp"), required=True, metavar="W",
                        help="critical power (W)")
    parser.add_argument("--wprime", type=number("wprime_j", "--wprime"), required=True, metavar="J",
                        help="W', the work capacity above CP (J), e.g. 20000")
    parser.add_argument("--pmax", type=number("max_power_w", "--pmax"), metavar="W",
                        help="most power at any moment (W; default 1.5 x CP)")
    parser.add_argument("--top-gear-speed", type=number("top_gear_speed_mps", "--top-gear-speed"), metavar="M/S",
                        help="speed at the optimal cadence in the top gear: above it the "
                             "most power falls as the power-cadence parabola (default: none)")
    parser.add_argument("--cda", type=number("cda_m2", "--cda"), required=True, metavar="M2")
    parser.add_argument("--crr", type=number("crr", "--crr"), required=True, metavar="X")
    parser.add_argument("--wind-speed", type=number("wind_speed_mps", "--wind-speed"), default=0.0, metavar="M/S")
    parser.add_argument("--wind-from", type=number("bearing_deg", "--wind-from"), default=0.0, metavar="DEG",
                        help="compass direction the wind blows from (0 north, 90 east)")
    parser.add_argument("--start-speed", type=number("start_speed_mps", "--start-speed"), default=8.0, metavar="M/S",
                        help="rolling start speed (default 8 m/s, as in the paper)")
    parser.add_argument("--resolution", type=number("grid_spacing_m", "--resolution"), default=10.0, metavar="M",
                        help="collocation grid spacing along the course (default 10 m)")
    parser.add_argument("--bike", type=checked(model_file, "--bike"), default="benchmark",
                        metavar="MODEL",
                        help="bicycle model the 3D plant rides (--model dart only)")
    parser.add_argument("--csv", type=output("--csv", (".csv",)), metavar="FILE", help="write the plan against distance as CSV")
    add_mass_model(parser)
    parser.set_defaults(run=run)


def check_options(args: argparse.Namespace) -> None:
    """ModelError unless --pmax is at least the critical power (each flag's own range is
    checked where it is parsed, ``workbench.cli.flags``), and unless the start speed is
    positive (the plan is solved over distance, with dt/dx = 1/V)."""
    if args.start_speed <= 0.0:
        raise ModelError("must be positive: the plan starts rolling", field="--start-speed",
                         value=args.start_speed)
    if args.pmax is not None and args.pmax < args.cp:
        raise ModelError(f"must be at least --cp ({args.cp:g} W)", field="--pmax",
                         value=args.pmax)


def run(args: argparse.Namespace) -> int:
    """Solve, then print the summary or JSON and write the optional CSV and plot."""
    from ...experiments.pacing import PowerLimit
    from ...experiments.pacing_study import DEFAULT_PMAX_FACTOR, pace

    check_options(args)
    course = read_course(resolve_course_path(args.course))
    rider = rider_from_args(args)
    physiology = CriticalPower(args.cp, args.wprime)
    pmax = args.pmax if args.pmax is not None else DEFAULT_PMAX_FACTOR * args.cp
    limit = PowerLimit(pmax, args.top_gear_speed)
    result = pace(course, rider, physiology, limit=limit,
                  wind=SteadyWind(args.wind_speed, args.wind_from), start_speed=args.start_speed,
                  resolution_m=args.resolution, model=args.model, bike_model=args.bike)
    if args.csv:
        result.frame().to_csv(args.csv, index=False)
    if args.plot:
        from ...plots.pacing import plot_pacing

        plot_pacing(course, result, args.plot)
    if args.json:
        print_json({**result.as_dict(), "mass": args.mass, "cda": args.cda,
                    "crr": args.crr, "rho": rider.rho})
        return 0
    print(f"{course.name}: {course.length / 1000:.3f} km, {course.total_ascent:.0f} m ascent; "
          f"CP {args.cp:g} W, W' {args.wprime / 1000:g} kJ, Pmax {pmax:g} W")
    print(f"  optimal plan   {result.time_s:8.1f} s  mean {result.mean_power_w:5.0f} W, "
          f"NP {result.normalized_power_w:5.0f} W, W' min {round(result.wprime_min_j):d} J")
    print(f"  constant power {result.constant_power_time_s:8.1f} s  at "
          f"{result.constant_power_w:5.0f} W")
    print(f"  saving         {result.saving_s:8.1f} s  ({result.saving_percent:.2f} %)")
    print(f"  re-simulated   {result.resimulated_time_s:8.1f} s  (point-mass model)")
    if result.dart is not None:
        dart = (f"{result.dart.time_s:8.1f} s" if result.dart.finished
                else f"did not finish ({result.dart.status})")
        print(f"  3D plant       {dart}")
    return 0

