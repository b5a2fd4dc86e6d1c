"""``fsmcheck info FILE NAME``: signals, states, reachable states, transitions, diameter."""

from __future__ import annotations

import argparse
import sys

from ..analyses.info import Info, describe
from ..analyses.statespace import subject_of
from ..engine.limits import format_size
from ..lang.loader import load_file
from . import exit_codes, jsonout
from .limits import add_limit_options, limits_of
from .subject import FILE_HELP, add_machine_argument, subject_name
from .workers import add_worker_options, workers_of


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("info", help="signals, states, reachable states and transitions",
                       description="Explore the state space of a machine or system and "
                                   "print its size: declared states, reachable states "
                                   "(modes with valuations), transitions and diameter.")
    p.add_argument("file", metavar="FILE", help=FILE_HELP)
    add_machine_argument(p, "name", "NAME")
    p.add_argument("--format", choices=["text", "json"], default="text")
    p.add_argument("--engine", choices=["explicit", "bdd"], default="explicit",
                   help="explicit: enumerate the reachable states (default); bdd: count "
                        "them on binary decision diagrams, exactly, where there are too "
                        "many to enumerate")
    add_limit_options(p, states="stop exploring after N states (exit 3)")
    add_worker_options(p)
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    limits = limits_of(args)
    spec = load_file(args.file)
    subject = subject_of(spec, subject_name(spec, args.name, "info", "describe"))
    if args.engine == "bdd":
        from ..compile.bdd import Unsupported
        from ..symbolic.bdd_reach import describe_bdd

        try:
            info = describe_bdd(subject, limits)
        except Unsupported as err:
            print(f"fsmcheck: info --engine bdd cannot count {subject.name}: {err}; use "
                  "--engine explicit", file=sys.stderr)
            return exit_codes.INCONCLUSIVE
    else:
        with workers_of(args, note=False):
            info = describe(subject, limits)
    if args.format == "json":
        jsonout.dump(info.to_json(), sys.stdout)
    else:
        print(format_info(info))
    return exit_codes.OK if info.complete else exit_codes.INCONCLUSIVE


def format_info(i: Info) -> str:
    def names(xs: tuple[str, ...]) -> str:
        from ..model.fsm_text import signals_text

        return signals_text(xs) if xs else "(none)"  # `x : {a, b}` for enumerated ones

    lines = [f"{i.kind} {i.name}"]
    if i.members:
        lines.append("  members:     " + ", ".join(
            m if m == machine else f"{m} = {machine}" for m, machine in i.members))
    lines.append(f"  inputs:      {names(i.inputs)}")
    lines.append(f"  outputs:     {names(i.outputs)}")
    if i.hidden:
        lines.append(f"  hidden:      {names(i.hidden)}")
    if i.variables:
        lines.append(f"  variables:   {names(i.variables)} ({i.valuations:,} valuations)")
    lines.append(f"  states:      {i.states:,} declared"
                 + (" (the product of the members')" if i.members else ""))
    lines.append(f"  initial:     {names(i.initial)}")
    more = "" if i.complete else f" so far (stopped by {i.limit})"
    lines.append(f"  reachable:   {i.reachable:,} states{more}")
    if i.bdd is None:
        lines.append(f"  transitions: {i.transitions:,} (state, input cube, successor)")
    else:
        lines.append(f"  reactions:   {i.transitions:,} (state, input values, the "
                     "transition each member takes)")
    lines.append(f"  diameter:    {i.diameter} reactions from an initial state")
    if i.bdd is None:
        lines.append(f"  engine:      {i.engine}, {i.memory:,} bytes "
                     f"({i.memory / max(i.reachable, 1):.1f} per state), {i.seconds:.2f} s")
    else:
        b = i.bdd
        lines.append(f"  engine:      {i.engine}: {b['peak_nodes']:,} nodes at the peak, "
                     f"{b['reorderings']} reorderings, {b['bdd_variables']} variables, "
                     f"{i.seconds:.2f} s")
    if i.parallel is not None:
        p = i.parallel
        memory = ", ".join(format_size(m) for m in p["worker_memory"])
        if p["exchange"] == "shared memory":
            lines.append(f"  workers:     {p['workers']} (processes, shared memory), "
                         f"{len(p['levels'])} levels; memory per worker {memory}")
        else:
            lines.append(f"  workers:     {p['workers']} ({p['exchange']}), "
                         f"{format_size(p['bytes_exchanged'])} exchanged over "
                         f"{len(p['levels'])} levels; memory per worker {memory}")
    if i.violations:
        n = i.violations
        lines.append(f"  violations:  {n:,} reaction{'' if n == 1 else 's'} "
                     f"leave{'s' if n == 1 else ''} a variable's range")
    return "\n".join(lines)
