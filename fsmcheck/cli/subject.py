"""Which machine or system of a file a command is about, when the command line names none.

``fsmcheck run light.fsm --inputs ...`` needs no machine name when the file defines one
machine; a file whose machines are the members of one system means that system (as
``explore`` always did). With several candidates the error lists them (exit 2).
"""

from __future__ import annotations

import argparse

from ..errors import Diagnostic, FsmUsageError
from ..lang.loader import Spec

FILE_HELP = "the .fsm file (or a .kiss2 or .dot machine)"
MACHINE_HELP = ("a machine or system of FILE (default: the file's only system, else its "
                "only machine)")


def add_machine_argument(p: argparse.ArgumentParser, dest: str = "machine",
                         metavar: str = "MACHINE", help_text: str = MACHINE_HELP) -> None:
    """The optional MACHINE positional argument of a command."""
    p.add_argument(dest, metavar=metavar, nargs="?", default=None, help=help_text)


def subject_name(spec: Spec, name: str | None, command: str, verb: str | None = None, *,
                 systems_only: bool = False) -> str:
    """``name``, or the subject the file implies: its only system, else its only machine
    (only systems with ``systems_only``). ``command`` is the sub-command, ``verb`` what
    it does to the subject (default: the command's name).

    Raises
    ------
    FsmUsageError
        When the file defines none, or several and no system among them stands out.
    """
    if name is not None:
        return name
    own = [n for n in spec.own if n in spec.systems or not systems_only]
    systems = [n for n in own if n in spec.systems]
    if len(systems) == 1:
        return systems[0]
    if len(own) == 1:
        return own[0]
    what = "system" if systems_only else "machine"
    verb = verb or command
    if not own:
        raise FsmUsageError(Diagnostic(f"{spec.path} defines no {what} to {verb}"))
    raise FsmUsageError(Diagnostic(
        f"{spec.path} defines {', '.join(own)}: name the one to {verb}", None,
        f"for example 'fsmcheck {command} {spec.path} {own[-1]}'"))
