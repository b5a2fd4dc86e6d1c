"""``fsmcheck minimise FILE MACHINE``: the quotient machine by bisimilarity, as ``.fsm``."""

from __future__ import annotations

import argparse
import sys

from ..analyses.minimise import minimise
from ..engine.limits import LimitReached
from ..lang.loader import load_file
from ..model.fsm_text import to_fsm_text
from . import exit_codes
from .limits import add_limit_options, limits_of, stopped_text
from .render_cmd import check_writable, write_output
from .subject import FILE_HELP, add_machine_argument, subject_name


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("minimise",
                       help="the machine with bisimilar states merged, as .fsm text",
                       description="Print MACHINE with its unreachable states dropped and "
                                   "its bisimilar states merged (for a deterministic machine: "
                                   "the minimal machine), as .fsm text.")
    p.add_argument("file", metavar="FILE", help=FILE_HELP)
    add_machine_argument(p)
    p.add_argument("-o", "--output", metavar="OUT", help="write the .fsm text to OUT")
    add_limit_options(p, states="stop after N reachable states (nothing written, exit 3)")
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    limits = limits_of(args)
    spec = load_file(args.file)
    machine = spec.machine(subject_name(spec, args.machine, "minimise"))
    check_writable(args.output or None)
    try:
        result = minimise(machine, limits)
    except LimitReached as stop:
        print(f"fsmcheck: {machine.name} not minimised: {stopped_text(stop)}",
              file=sys.stderr)
        return exit_codes.INCONCLUSIVE
    n, k = len(machine.states), len(result.machine.states)
    comments = [f"{machine.name} minimised by fsmcheck: {n} state{'s' if n != 1 else ''} -> "
                f"{k} state{'s' if k != 1 else ''} (bisimilar states merged)"]
    comments += [f"  {c[0]} stands for {', '.join(c)}" for c in result.classes if len(c) > 1]
    if result.unreachable:
        comments.append(f"  unreachable, dropped: {', '.join(result.unreachable)}")
    text = to_fsm_text(result.machine, comments)
    write_output(args.output or None, text, "fsm")
    return exit_codes.OK
