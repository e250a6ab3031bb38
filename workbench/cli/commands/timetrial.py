"""``workbench timetrial COURSE``: predicted time over a course at a power."""

from __future__ import annotations

import argparse

from ...core.errors import ModelError
from ...core.run_status import announce
from ...course.course_files import read_course
from ...experiments.time_trial import moving_power_trace, time_trial
from ...plots.time_trial import plot_time_trial
from ...recordings.ride_files import read_ride
from ...reduced.martin_pointmass import PowerTrace, SteadyWind
from ..flags import checked, number
from ..model_options import model_file
from ..ride_options import add_mass_model, print_json, resolve_course_path, rider_from_args


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "timetrial", help="predicted time over a course at a constant power or a ride's power",
        description="Predicted time over COURSE (a GPX/TCX/FIT/CSV file or a shipped course "
                    "name, e.g. undulating_2_5_mile) with the Martin et al. 1998 point-mass "
                    "model, from a rolling start. A run that does not finish (it stalls on a "
                    "climb, falls or runs out of time) has no time: its status and reason say "
                    "why and where.")
    parser.add_argument("course", metavar="COURSE")
    power = parser.add_mutually_exclusive_group(required=True)
    power.add_argument("--power", type=number("power_w", "--power"), metavar="W",
                       help="constant power (W)")
    power.add_argument("--power-file", metavar="RIDE",
                       help="ride file whose power trace (moving seconds) drives the model")
    parser.add_argument("--cda", type=number("cda_m2", "--cda"), required=True, metavar="M2")
    parser.add_argument("--crr", type=number("crr", "--crr"), required=True, metavar="X")
    parser.add_argument("--wind-speed", type=number("wind_speed_mps", "--wind-speed"),
                        default=0.0, metavar="M/S")
    parser.add_argument("--wind-from", type=number("bearing_deg", "--wind-from"), default=0.0,
                        metavar="DEG",
                        help="compass direction the wind blows from (0 north, 90 east)")
    parser.add_argument("--start-speed", type=number("start_speed_mps", "--start-speed"),
                        default=8.0, metavar="M/S",
                        help="rolling start speed (default 8 m/s, as in the paper)")
    parser.add_argument("--bike", type=checked(model_file, "--bike"), default="benchmark",
                        metavar="MODEL",
                        help="bicycle model the 3D plant rides (--model dart only)")
    add_mass_model(parser)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    course = read_course(resolve_course_path(args.course))
    rider = rider_from_args(args)
    if args.power_file:
        ride = read_ride(args.power_file)
        if not ride.frame["power"].notna().any():
            raise ModelError("the ride has no power channel", source=ride.source,
                             field="power")
        power: float | PowerTrace = moving_power_trace(ride, 0.0, ride.duration)[0]
    else:
        power = args.power
    result = time_trial(course, rider, power, wind=SteadyWind(args.wind_speed, args.wind_from),
                        start_speed=args.start_speed, model=args.model,
                        bike_model=args.bike)
    announce(f"the {args.model} run over {course.name}", result.status, result.reason)
    if args.plot:
        plot_time_trial(course, result, args.plot)
    if args.json:
        print_json({**result.as_dict(), "course": course.name,
                    "course_length_m": course.length, "cda": args.cda, "crr": args.crr,
                    "mass": args.mass, "rho": rider.rho})
    elif result.finished:
        minutes, seconds = divmod(result.time_s, 60.0)
        print(f"{course.name}: {course.length / 1000:.3f} km, {course.total_ascent:.0f} m "
              f"ascent; {args.model}: {int(minutes)}:{seconds:05.2f} "
              f"({result.time_s:.1f} s), mean {result.mean_speed_mps * 3.6:.2f} km/h")
    else:
        print(f"{course.name}: {course.length / 1000:.3f} km, {course.total_ascent:.0f} m "
              f"ascent; {args.model}: did not finish ({result.status}) after "
              f"{result.distance_m / 1000:.3f} km: {result.reason}")
    return 0
