"""``fsmcheck import kiss2|dot FILE``: another format's machine, printed as ``.fsm`` text."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..importers.dot import KINDS, read_dot_machine
from ..importers.kiss2 import load_kiss2
from ..model.fsm_text import to_fsm_text
from . import exit_codes


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("import", help="print a KISS2 or DOT machine as .fsm text",
                       description="Read a machine written in another format (KISS2, or "
                                   "a Mealy/Moore machine or DFA in Graphviz DOT) and print "
                                   "it as a .fsm machine block.")
    p.add_argument("format", choices=["kiss2", "dot"], help="the format of FILE")
    p.add_argument("file", metavar="FILE", help="the KISS2 or DOT file to read")
    p.add_argument("--dont-care", choices=["absent", "choice"], default="absent",
                   help="kiss2: read a '-' output bit as absent (default) or as a "
                        "non-deterministic choice of both values")
    p.add_argument("--kind", choices=list(KINDS), default="auto",
                   help="dot: read the graph as a Mealy machine ('in / out' edge labels), "
                        "a Moore machine (outputs in the node labels) or a DFA "
                        "(doublecircle states accept); auto (default) tells them apart")
    p.add_argument("-o", "--output", metavar="OUT", default=None,
                   help="write the .fsm text to OUT instead of stdout")
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    name = Path(args.file).name
    if args.format == "dot":
        dm = read_dot_machine(args.file, kind=args.kind)
        machine = dm.machine
        comments = [f"Imported from {name} ({dm.kind} machine in DOT) by fsmcheck import dot."]
        if dm.kind == "mealy":
            comments.append("An edge 'in / out' is a transition when i == in / o = out.")
        elif dm.kind == "moore":
            comments += ["An edge 'in' into state s is a transition when i == in / o = the "
                         "output of s;",
                         f"the initial state's own output (of the empty word) is "
                         f"{dm.initial_output!r}."]
        else:
            comments += ["An edge 'in' is a transition when i == in, emitting accept when it "
                         "enters an accepting state;",
                         "the empty word is "
                         + ("accepted." if dm.initial_output else "not accepted.")]
        renamed = [f"{s} = {i!r}" for s, i in dm.state_ids.items() if s != i]
        if renamed:
            shown = ", ".join(renamed[:8]) + (", ..." if len(renamed) > 8 else "")
            comments.append(f"States renamed from their DOT ids: {shown}")
    else:
        machine = load_kiss2(args.file, dont_care=args.dont_care)
        comments = [f"Imported from {name} (KISS2) by fsmcheck import kiss2.",
                    "Signals are named by .ilb/.ob, else in0.. and out0..; '-' input bits "
                    "are don't cares;",
                    "'-' output bits read as "
                    + ("a non-deterministic choice." if args.dont_care == "choice"
                       else "absent.")]
    text = to_fsm_text(machine, comments)
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return exit_codes.OK
