"""``fsmcheck export --format FMT FILE NAME``: a machine in another tool's format."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..export import FORMATS, export_machine
from ..lang.loader import load_file
from . import exit_codes
from .subject import FILE_HELP, add_machine_argument, subject_name


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("export", help="write a machine as DOT, Mermaid, KISS2, Promela, "
                                      "NuSMV or SCXML",
                       description="Write machine NAME of FILE in another tool's format.")
    p.add_argument("--format", choices=list(FORMATS), required=True)
    p.add_argument("file", metavar="FILE", help=FILE_HELP)
    add_machine_argument(p, "name", "NAME")
    p.add_argument("-o", "--output", metavar="OUT", default=None,
                   help="write to OUT instead of stdout")
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    spec = load_file(args.file)
    machine = spec.machine(subject_name(spec, args.name, "export"))
    text = export_machine(machine, args.format)
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return exit_codes.OK
