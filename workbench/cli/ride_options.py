"""Shared command-line helpers for the time-trial, predict and fit-aero commands."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..core.errors import ModelError
from ..core.paths import COURSES_DIR
from ..reduced.martin_pointmass import RiderBike
from .flags import number, plot
from .output import to_json


def resolve_course_path(text: str) -> Path:
    """A course file path, or the name of a file in ``courses/`` (with or without suffix)."""
    path = Path(text)
    if path.is_file():
        return path
    is_plain_name = path.name == text and not any(ch in text for ch in "*?[]")
    matches = (sorted(COURSES_DIR.glob(f"{text}.*"))
               if is_plain_name and COURSES_DIR.is_dir() else [])
    if matches:
        return matches[0]
    names = sorted(p.stem for p in COURSES_DIR.glob("*")) if COURSES_DIR.is_dir() else []
    raise ModelError(f"no such course file or shipped course (shipped: {', '.join(names)})",
                     field="COURSE", value=text)


def rider_from_args(args: argparse.Namespace) -> RiderBike:
    """The point-mass rider of ``--mass``, ``--cda``, ``--crr`` and ``--rho`` (the model's
    default air density when ``--rho`` is not given)."""
    return RiderBike(mass=args.mass, cda=args.cda, crr=args.crr,
                     **({} if args.rho is None else {"rho": args.rho}))


def add_mass_model(parser: argparse.ArgumentParser, *, model: bool = True) -> None:
    """``--mass`` and (optionally) ``--model``, ``--json``, ``--plot`` flags."""
    parser.add_argument("--mass", type=number("total_mass_kg", "--mass"), required=True,
                        metavar="KG",
                        help="total mass of rider and bicycle (kg)")
    parser.add_argument("--rho", type=number("rho_kgm3", "--rho"), metavar="KG/M3",
                        help="air density (default: from the ride's temperature and altitude,"
                             " or 1.226)")
    if model:
        parser.add_argument("--model", choices=("pointmass", "dart"), default="pointmass",
                            help="point-mass model (Martin 1998) or the 3D DART plant "
                                 "(rolling start at --start-speed, or for a ride at its "
                                 "recorded speed; at least 3 m/s)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--plot", metavar="FILE.png", type=plot(), help="save a plot")


def print_json(payload: dict) -> None:
    """The payload as strict JSON (NaN and infinities as null), indented."""
    print(to_json(payload, indent=2))
