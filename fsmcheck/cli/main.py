"""The ``fsmcheck`` entry point: sub-commands, and the boundary where errors become text.

No traceback reaches the user: errors about their input are :class:`FsmError` and print
as ``file:line:col: error: ...`` with exit code 2; anything else is reported as an
internal error in one line (``FSMCHECK_DEBUG=1`` shows the traceback).

Start-up is kept short: a sub-command's module (and what it needs: lark, numpy, z3...)
is imported only when that command is chosen, so ``fsmcheck --version`` and
``fsmcheck --help`` import none of them (``benchmarks/bench_startup.py`` measures it).
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import sys
from collections.abc import Sequence
from pathlib import Path

from .. import __version__
from ..errors import Diagnostic, FsmError, did_you_mean
from . import exit_codes, terminal
from .terminal import VisibleText

# Every sub-command: its name, its module in fsmcheck.cli and the line `fsmcheck --help`
# shows. A module is imported only when its command is chosen. A new command is one line
# here (its module has `add_parser(sub)`, which sets `execute`).
COMMANDS: dict[str, tuple[str, str]] = {
    "check": ("check_cmd", "run every check in .fsm files (directories: all *.fsm)"),
    "run": ("run_cmd", "the trace of a machine on an input sequence"),
    "render": ("render_cmd", "the state diagram of a machine (.svg .png .pdf .dot)"),
    "tree": ("tree_cmd", "the computation tree for an input sequence"),
    "wave": ("wave_cmd", "a timing diagram of a run (.svg .vcd .json WaveDrom)"),
    "import": ("import_cmd", "print a KISS2 or DOT machine as .fsm text"),
    "export": ("export_cmd", "write a machine as DOT, Mermaid, KISS2, Promela, NuSMV or "
                             "SCXML"),
    "refines": ("refines_cmd", "is IMPL a refinement of SPEC?"),
    "minimise": ("minimise_cmd", "the machine with bisimilar states merged, as .fsm text"),
    "conform": ("conform_cmd", "does a recorded log conform to SPEC?"),
    "info": ("info_cmd", "signals, states, reachable states and transitions"),
    "compose": ("compose_cmd", "the composed system, flattened, as .fsm text"),
    "explore": ("explore_cmd", "a self-contained HTML page to step through a machine, a "
                               "system or a counterexample"),
    "testgen": ("testgen_cmd", "a complete test suite for SPEC (W, Wp, HSI)"),
    "learn": ("learn_cmd", "learn a model of an implementation, check it refines SPEC"),
    "simulate": ("simulate_cmd", "a hybrid automaton's run (exact event times)"),  # hybrid.md
}

# The options every command takes that have a value (for finding the command's name).
_COMMON_VALUED = ("--color",)


class _Parser(argparse.ArgumentParser):
    chosen: argparse.ArgumentParser | None = None  # the sub-command's parser, once known

    def error(self, message: str) -> None:  # type: ignore[override]
        # Words left over are found by the top level, but belong to the sub-command.
        about = self.chosen if self.chosen is not None else self
        about.print_usage(sys.stderr)
        terminal.print_diagnostic("fsmcheck: " + usage_diagnostic(message, about).render(),
                                  sys.stderr)
        raise SystemExit(exit_codes.ERROR)


def usage_diagnostic(message: str, parser: argparse.ArgumentParser) -> Diagnostic:
    """argparse's ``message`` in fsmcheck's words, with a "did you mean" for a mistyped
    option or choice."""
    options = [o for a in parser._actions for o in a.option_strings]
    m = re.match(r"unrecognized arguments: (.*)", message)
    if m:
        words = m.group(1).split()
        bad = next((w for w in words if w.startswith("-")), None)
        if bad is not None:
            name = bad.split("=", 1)[0]
            return Diagnostic(f"unknown option '{name}'", None, did_you_mean(name, options)
                              or f"'{parser.prog} --help' lists the options")
        return Diagnostic(f"unexpected argument{'s' if len(words) > 1 else ''} "
                          f"{', '.join(repr(w) for w in words)}", None,
                          f"'{parser.prog} --help' shows what it takes")
    m = re.match(r"ambiguous option: (\S+) could match (.*)", message)
    if m:
        name = m.group(1).split("=", 1)[0]
        matches = [x.strip() for x in m.group(2).split(",")]
        return Diagnostic(f"unknown option '{name}'", None, did_you_mean(name, matches)
                          or f"did you mean {' or '.join(repr(x) for x in matches)}?")
    m = re.match(r"argument (\S+): invalid choice: '([^']*)' \(choose from (.*)\)", message)
    if m:
        choices = [c.strip().strip("'") for c in m.group(3).split(",")]
        return Diagnostic(f"{m.group(1)}: '{m.group(2)}' is not one of "
                          f"{', '.join(choices)}", None, did_you_mean(m.group(2), choices))
    if message.startswith("the following arguments are required"):
        return Diagnostic(message, None, f"'{parser.prog} --help' shows what it takes")
    return Diagnostic(message)


def command_of(argv: Sequence[str]) -> str | None:
    """The sub-command's name: the first word that is not an option (or its value)."""
    words = iter(argv)
    for word in words:
        if word == "--":
            return next(words, None)
        if word in _COMMON_VALUED:
            next(words, None)
        elif not word.startswith("-") or word == "-":
            return word
    return None


def add_common_options(p: argparse.ArgumentParser, top: bool = False) -> None:
    """``--color``, ``-q`` and ``-v`` (docs/cli.md), before or after the command's name
    (SUPPRESS keeps a sub-command's default from undoing the top level's), and, for a
    sub-command, ``--allow-import``."""
    p.add_argument("--color", choices=terminal.COLOR_CHOICES, default=argparse.SUPPRESS,
                   help="colour verdicts and errors: auto (default: on a terminal, unless "
                        "NO_COLOR is set), always or never")
    p.add_argument("-q", "--quiet", action="count", default=argparse.SUPPRESS,
                   help="print less: no progress or notes; check prints only the checks "
                        "that do not hold, and the summary")
    p.add_argument("-v", "--verbose", action="count", default=argparse.SUPPRESS,
                   help="print more: check also prints the evidence of the checks that "
                        "hold, and the time each check took")
    if not top and p.prog.split()[-1] != "import":  # 'import' reads no .fsm file
        p.add_argument("--allow-import", action="append", default=[], metavar="PATH",
                       help="let `import` read below PATH too (a directory, or one file); "
                            "without it imports read only below the directories of the "
                            "files given, the directories given and the current directory")
        p.add_argument("--allow-python", action="store_true",
                       help='let `import "py:pkg.module:Class"` lines in .fsm files import '
                            "Python modules, which runs their code (a pkg.module:Class "
                            "given on the command line is always read)")


def build_parser(command: str | None = "") -> argparse.ArgumentParser:
    """The command line's parser. With ``command`` (a name in :data:`COMMANDS`) only that
    sub-command's module is imported and its options known; with None no module is
    (``--help`` lists the commands); by default every one is."""
    p = _Parser(prog="fsmcheck",
                description="A model checker and trace explorer for finite-state machines.",
                epilog="'fsmcheck COMMAND --help' shows the options of COMMAND.")
    p.add_argument("--version", action="version", version=f"fsmcheck {__version__}")
    add_common_options(p, top=True)
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name, (module, help_text) in COMMANDS.items():
        if command == "" or name == command:
            importlib.import_module(f"{__package__}.{module}").add_parser(sub)
            add_common_options(sub.choices[name])
            if command:
                p.chosen = sub.choices[name]
        else:  # listed by --help, never parsed
            sub.add_parser(name, help=help_text, add_help=False)
    return p


def import_roots(args: argparse.Namespace) -> list[str]:
    """Where the imports of the specs named on the command line may read, besides the
    current directory: the directories of the files, the directories, and
    ``--allow-import``."""
    given = [*getattr(args, "paths", ()), *([args.file] if hasattr(args, "file") else [])]
    given = [p.rsplit(":", 1)[0] if not Path(p).exists() else p for p in given]
    return [*(p if Path(p).is_dir() else str(Path(p).parent) for p in given),
            *getattr(args, "allow_import", ())]


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``fsmcheck ARGV``; the exit code (docs/cli.md)."""
    stdout, stderr = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = VisibleText(stdout), VisibleText(stderr)
    try:
        return _main(argv)
    finally:
        terminal.end_progress()
        sys.stdout, sys.stderr = stdout, stderr


def _main(argv: Sequence[str] | None) -> int:
    words = list(sys.argv[1:] if argv is None else argv)
    command = command_of(words)
    if command is not None and command not in COMMANDS:
        terminal.print_diagnostic("fsmcheck: " + Diagnostic(
            f"unknown command '{command}'", None, did_you_mean(command, COMMANDS)
            or f"the commands are {', '.join(COMMANDS)}").render(), sys.stderr)
        return exit_codes.ERROR
    args = build_parser(command).parse_args(words)
    terminal.configure(getattr(args, "color", "auto"),
                       getattr(args, "verbose", 0) - getattr(args, "quiet", 0),
                       getattr(args, "changes", False))
    try:
        from ..lang.loader import allow_python_imports, use_import_roots

        with use_import_roots(import_roots(args)), \
                allow_python_imports(getattr(args, "allow_python", False)) as notes:
            code: int = args.execute(args)
        sys.stdout.flush()
        if terminal.verbosity() >= 0:
            for note in dict.fromkeys(notes):
                print(f"fsmcheck: note: {note}", file=sys.stderr)
        return code
    except FsmError as err:
        sys.stdout.flush()
        terminal.print_diagnostic(err.render(), sys.stderr)
        return exit_codes.ERROR
    except KeyboardInterrupt:
        print("fsmcheck: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return exit_codes.OK
    except Exception as err:
        if os.environ.get("FSMCHECK_DEBUG"):
            raise
        print(f"fsmcheck: internal error: {type(err).__name__}: {err} "
              "(please report it; FSMCHECK_DEBUG=1 shows the traceback)", file=sys.stderr)
        return exit_codes.ERROR


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
