"""``workbench serve``: the browser workbench on 127.0.0.1:8080 (see ``workbench.gui``)."""

from __future__ import annotations

import argparse

from ...gui.binding import DEFAULT_HOST, check_host
from ...gui.scenario_menu import SCENARIOS, SELF_STABILITY, USER_SCENARIO
from ..flags import checked, number


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``serve`` command."""
    parser = subparsers.add_parser(
        "serve", help="the browser workbench: the live bicycle, sliders and plots",
        description="Start the browser workbench (a viser server) and print its URL. It binds "
                    "127.0.0.1 only unless --host says otherwise.")
    add_arguments(parser)
    parser.set_defaults(run=run)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The flags shared by ``workbench serve`` and ``launch.py``."""
    parser.add_argument("--host", default=DEFAULT_HOST, type=checked(check_host, "--host"),
                        help="interface to bind (default 127.0.0.1: this machine only, as "
                             "is an empty host; 0.0.0.0 exposes the workbench to the "
                             "network); it must resolve and be an address of this machine")
    parser.add_argument("--port", type=number("port", "--port"), default=8080,
                        help="port, 1-65535 (default 8080; the next free one if it is busy)")
    parser.add_argument("--model", default="road59",
                        help="model name or .toml path (default road59: the paper's size-59 "
                             "road bicycle with its 70 kg rider; benchmark is Meijaard 2007's)")
    parser.add_argument("--course", default=None,
                        help="course file (GPX, TCX, FIT, CSV) for the time-trial scenario "
                             "(default courses/undulating_2_5_mile.csv)")
    parser.add_argument("--scenario", default=None, choices=SCENARIOS + (USER_SCENARIO,),
                        help=f"scenario to start (default {SELF_STABILITY}, or "
                             f"{USER_SCENARIO!r} with --scenario-file)")
    parser.add_argument("--scenario-file", metavar="PATH.toml", default=None,
                        help=f"a scenario file of your own (docs/scenarios.md): the menu gets "
                             f"{USER_SCENARIO!r}, which runs it live on the model it names "
                             "(--model is then not used)")
    parser.add_argument("--max-sessions", type=number("max_sessions", "--max-sessions"),
                        default=None,
                        help="most simulations at once, one per browser tab (default: two per "
                             "core); a tab beyond it is told the server is full")
    parser.add_argument("--shared", action="store_true",
                        help="presenter mode: one simulation that every tab shows and drives "
                             "(the lecture set-up) instead of one per tab")
    parser.add_argument("--seconds", type=number("serve_seconds", "--seconds"), default=None,
                        help="stop after this many seconds, 0 or more (default: run until "
                             "Ctrl-C)")


def run(args: argparse.Namespace) -> int:
    """Start the workbench, print the URL, serve until interrupted (or ``--seconds``)."""
    from ...gui.serve import serve  # viser and the plant: only for this command
    from ...scenario.scenario import Scenario

    subject = args.model if args.scenario_file is None else \
        Scenario.from_toml(args.scenario_file)
    serve(subject, host=args.host, port=args.port, scenario=args.scenario,
          course=args.course, seconds=args.seconds, shared=args.shared,
          max_sessions=args.max_sessions)
    return 0
