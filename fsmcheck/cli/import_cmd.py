"""``fsmcheck import kiss2 FILE``: another format's machine, printed as ``.fsm`` text."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..importers.kiss2 import load_kiss2
from ..model.fsm_text import to_fsm_text
from . import exit_codes


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("import", help="print a KISS2 machine as .fsm text",
                       description="Read a machine written in another format and print it "
                                   "as a .fsm machine block.")
    p.add_argument("format", choices=["kiss2"], help="the format of FILE")
    p.add_argument("file", metavar="FILE")
    p.add_argument("--dont-care", choices=["absent", "choice"], default="absent",
                   help="read a '-' output bit as absent (default) or as a "
                        "non-deterministic choice of both values")
    p.add_argument("-o", "--output", metavar="OUT", default=None,
                   help="write the .fsm text to OUT instead of stdout")
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    machine = load_kiss2(args.file, dont_care=args.dont_care)
    comments = [f"Imported from {Path(args.file).name} (KISS2) by fsmcheck import kiss2.",
                "Signals are named by .ilb/.ob, else in0.. and out0..; '-' input bits are "
                "don't cares;",
                "'-' output bits read as "
                + ("a non-deterministic choice." if args.dont_care == "choice" else "absent.")]
    text = to_fsm_text(machine, comments)
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return exit_codes.OK
