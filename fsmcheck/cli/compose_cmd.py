"""``fsmcheck compose FILE SYSTEM``: the composed system, flattened, as ``.fsm`` text."""

from __future__ import annotations

import argparse

from ..compose.as_text import system_fsm_text
from ..errors import Diagnostic, FsmUsageError, did_you_mean
from ..lang.loader import load_file
from . import exit_codes
from .render_cmd import check_writable, write_output
from .subject import FILE_HELP, add_machine_argument, subject_name


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("compose", help="the composed system, flattened, as .fsm text",
                       description="Print SYSTEM of FILE flattened into one machine, as "
                                   ".fsm text that loads back to a machine with the same "
                                   "behaviors.")
    p.add_argument("file", metavar="FILE", help=FILE_HELP)
    add_machine_argument(p, "system", "SYSTEM", "a system of FILE (default: its only system)")
    p.add_argument("--all-states", action="store_true",
                   help="every combination of member states, reachable or not")
    p.add_argument("-o", "--output", metavar="OUT", default=None,
                   help="write the text to OUT instead of stdout")
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    spec = load_file(args.file)
    args.system = subject_name(spec, args.system, "compose", "flatten", systems_only=True)
    system = spec.systems.get(args.system)
    if system is None:
        hint = did_you_mean(args.system, spec.systems) or (
            f"{args.system} is a machine, not a system" if args.system in spec.machines
            else f"{args.system} is a hybrid automaton: composing it is not supported yet"
            if args.system in spec.hybrids
            else f"the systems of {args.file} are {', '.join(spec.systems)}"
            if spec.systems else f"{args.file} defines no system")
        raise FsmUsageError(Diagnostic(f"no system '{args.system}' in {args.file}", None,
                                       hint))
    text = system_fsm_text(system, all_states=args.all_states)
    check_writable(args.output or None)
    write_output(args.output or None, text, "fsm")
    return exit_codes.OK
