"""``fsmcheck conform FILE SPEC LOG``: could SPEC have produced the recorded log?"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ..analyses.conformance import check_conformance, read_log
from ..lang.loader import load_file
from . import exit_codes
from .subject import FILE_HELP, add_machine_argument, subject_name


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("conform", help="does a recorded log conform to SPEC?",
                       description="Check a log of reactions recorded from an implementation "
                                   "against SPEC: CSV with a header of signal names and 0/1 "
                                   'cells, or JSON lines {"input": [...], "output": [...]}. '
                                   "The log streams: its length does not matter.")
    p.add_argument("file", metavar="FILE", help=FILE_HELP)
    add_machine_argument(p, "spec", "SPEC", "the machine or system of FILE the log is "
                         "checked against (default: the file's only system, else its only "
                         "machine)")
    p.add_argument("log", metavar="LOG", help="the recorded reactions: CSV (.csv) or JSON "
                                              "lines")
    p.add_argument("--ignore", default="", metavar="COLUMNS",
                   help="CSV columns that are not signals (comma-separated), e.g. time")
    p.add_argument("--format", choices=["text", "json"], default="text")
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    spec_file = load_file(args.file)
    spec = spec_file.machine(subject_name(spec_file, args.spec, "conform",
                                          "check the log against"))
    ignore = [c.strip() for c in args.ignore.split(",") if c.strip()]
    r = check_conformance(spec, read_log(spec, args.log, ignore))
    if args.format == "json":
        entry: dict[str, Any] = {"file": args.file, "subject": spec.name, "log": args.log,
                                 "check": "conform", "status": r.status,
                                 "message": r.message, "reactions": r.reactions}
        if r.reaction is not None:
            entry["failing_reaction"] = {"index": r.failing_index, "line": r.failing_line,
                                         "input": sorted(r.reaction[0]),
                                         "output": sorted(r.reaction[1])}
            entry["states_before"] = list(r.states_before)
        else:
            entry["final_states"] = list(r.final_states)
        json.dump(entry, sys.stdout, indent=2)
        print()
    else:
        verdict = "holds" if r.holds else "FAILS"
        print(f"{args.log}: conforms to {spec.name} ... {verdict}")
        print(f"    {r.message}")
    return exit_codes.OK if r.holds else exit_codes.FAILS
