"""``workbench worth COURSE``: seconds saved by each standard change on a course."""

from __future__ import annotations

import argparse

from ...core.errors import ModelError
from ...course.course_files import read_course
from ...reduced.martin_pointmass import SteadyWind
from ...reduced.wprime import DEFAULT_WPRIME_J, CriticalPower
from ..flags import number
from ..ride_options import add_mass_model, print_json, resolve_course_path, rider_from_args


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``worth`` command."""
    parser = subparsers.add_parser(
        "worth", help="what -1 kg, -0.01 m^2 CdA, -0.001 Crr, +10 W and pacing are worth",
        description="Seconds saved on COURSE (a course file or a shipped course name) at a "
                    "constant --power by each standard change: 1 kg less mass, 0.01 m^2 less "
                    "CdA, 0.001 less Crr, 10 W more, and optimal pacing under W' balance "
                    "instead of the best constant power (CP defaults to --power, W' to "
                    "20 kJ), on the Martin et al. 1998 point-mass model.")
    parser.add_argument("course", metavar="COURSE")
    parser.add_argument("--power", type=number("power_w", "--power"), required=True, metavar="W",
                        help="constant power of the base ride (W)")
    parser.add_argument("--cda", type=number("cda_m2", "--cda"), required=True, metavar="M2")
    parser.add_argument("--crr", type=number("crr", "--crr"), required=True, metavar="X")
    parser.add_argument("--wind-speed", type=number("wind_speed_mps", "--wind-speed"), default=0.0, metavar="M/S")
    parser.add_argument("--wind-from", type=number("bearing_deg", "--wind-from"), default=0.0, metavar="DEG",
                        help="compass direction the wind blows from (0 north, 90 east)")
    parser.add_argument("--start-speed", type=number("start_speed_mps", "--start-speed"), default=8.0, metavar="M/S",
                        help="rolling start speed (default 8 m/s, as in the paper)")
    parser.add_argument("--cp", type=number("critical_power_w", "--cp"), metavar="W",
                        help="critical power for the pacing line (W; default --power)")
    parser.add_argument("--wprime", type=number("wprime_j", "--wprime"), default=DEFAULT_WPRIME_J, metavar="J",
                        help=f"W' for the pacing line (J; default {DEFAULT_WPRIME_J:.0f}, an "
                             "assumed value)")
    parser.add_argument("--pmax", type=number("max_power_w", "--pmax"), metavar="W",
                        help="most power for the pacing line (W; default 1.5 x CP)")
    add_mass_model(parser, model=False)
    parser.set_defaults(run=run)


def check_options(args: argparse.Namespace) -> None:
    """ModelError unless --pmax is at least the critical power (each flag's own range is
    checked where it is parsed, ``workbench.cli.flags``)."""
    if args.power <= 0.0:
        raise ModelError("must be positive: the rider must ride to be timed", field="--power",
                         value=args.power)
    cp = args.cp if args.cp is not None else args.power
    if args.pmax is not None and args.pmax < cp:
        raise ModelError(f"must be at least the critical power ({cp:g} W)", field="--pmax",
                         value=args.pmax)


def run(args: argparse.Namespace) -> int:
    """Ride the base and each change, then print the table or JSON and the optional plot."""
    from ...experiments.pacing import PowerLimit
    from ...experiments.worth import worth

    check_options(args)
    course = read_course(resolve_course_path(args.course))
    rider = rider_from_args(args)
    physiology = CriticalPower(args.cp if args.cp is not None else args.power, args.wprime)
    result = worth(course, rider, args.power, wind=SteadyWind(args.wind_speed, args.wind_from),
                   start_speed=args.start_speed, physiology=physiology,
                   limit=None if args.pmax is None else PowerLimit(args.pmax))
    if args.plot:
        from ...plots.worth import plot_worth

        plot_worth(result, args.plot)
    if args.json:
        print_json({**result.as_dict(), "mass": args.mass, "cda": args.cda, "crr": args.crr,
                    "rho": rider.rho})
        return 0
    print(f"{course.name}: {course.length / 1000:.3f} km at {args.power:g} W constant: "
          f"{result.base_time_s:.1f} s")
    print(f"  {'change':<16}{'saving (s)':>11}{'saving (%)':>12}")
    for line in result.lines:
        print(f"  {line.change:<16}{line.saving_s:>11.2f}{line.saving_percent:>12.3f}")
    pacing = result.pacing
    print(f"  (pacing: CP {pacing.physiology.cp:g} W, W' {pacing.physiology.wprime / 1000:g} "
          f"kJ, Pmax {pacing.limit.max_power:g} W, against the best constant "
          f"{pacing.constant_power_w:.0f} W: {pacing.constant_power_time_s:.1f} s)")
    return 0
