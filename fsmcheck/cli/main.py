"""The ``fsmcheck`` entry point: sub-commands, and the boundary where errors become text.

No traceback reaches the user: errors about their input are :class:`FsmError` and print
as ``file:line:col: error: ...`` with exit code 2; anything else is reported as an
internal error in one line (``FSMCHECK_DEBUG=1`` shows the traceback).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TextIO

from .. import __version__
from ..errors import FsmError, visible
from ..lang.loader import allow_python_imports, use_import_roots
from . import (
    check_cmd,
    compose_cmd,
    conform_cmd,
    exit_codes,
    explore_cmd,
    export_cmd,
    import_cmd,
    info_cmd,
    learn_cmd,
    minimise_cmd,
    refines_cmd,
    render_cmd,
    run_cmd,
    simulate_cmd,
    testgen_cmd,
    tree_cmd,
    wave_cmd,
)

COMMANDS = [
    check_cmd,
    run_cmd,
    render_cmd,
    tree_cmd,
    wave_cmd,
    import_cmd,
    export_cmd,
    refines_cmd,
    minimise_cmd,
    conform_cmd,
    info_cmd,
    compose_cmd,
    explore_cmd,
    testgen_cmd,
    learn_cmd,
    simulate_cmd,  # hybrid automata (docs/hybrid.md)
]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        print(f"fsmcheck: error: {message}", file=sys.stderr)
        raise SystemExit(exit_codes.ERROR)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="fsmcheck",
                description="A model checker and trace explorer for finite-state machines.")
    p.add_argument("--version", action="version", version=f"fsmcheck {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for cmd in COMMANDS:
        cmd.add_parser(sub)
    for name, command in sub.choices.items():
        if name != "import":  # 'import' reads a KISS2 or DOT file, which imports nothing
            command.add_argument(
                "--allow-import", action="append", default=[], metavar="PATH",
                help="let `import` read below PATH too (a directory, or one file); without "
                     "it imports read only below the directories of the files given, the "
                     "directories given and the current directory")
            command.add_argument(
                "--allow-python", action="store_true",
                help='let `import "py:pkg.module:Class"` lines in .fsm files import Python '
                     "modules, which runs their code (a pkg.module:Class given on the "
                     "command line is always read)")
    return p


def import_roots(args: argparse.Namespace) -> list[str]:
    """Where the imports of the specs named on the command line may read, besides the
    current directory: the directories of the files, the directories, and
    ``--allow-import``."""
    given = [*getattr(args, "paths", ()), *([args.file] if hasattr(args, "file") else [])]
    return [*(p if Path(p).is_dir() else str(Path(p).parent) for p in given),
            *getattr(args, "allow_import", ())]


class VisibleText:
    """A text stream that writes control characters as ``\\uXXXX`` escapes
    (:func:`fsmcheck.errors.visible`): what fsmcheck prints cannot drive a terminal (an
    ESC sequence in a file name, a log's signal name), and JSON stays valid and exact.
    Everything but ``write`` is the wrapped stream's (``buffer`` for binary output)."""

    def __init__(self, stream: TextIO):
        self.stream = stream

    def write(self, text: str) -> int:
        self.stream.write(visible(text))
        return len(text)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.stream, name)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``fsmcheck ARGV``; the exit code (docs/cli.md)."""
    stdout, stderr = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = VisibleText(stdout), VisibleText(stderr)
    try:
        return _main(argv)
    finally:
        sys.stdout, sys.stderr = stdout, stderr


def _main(argv: Sequence[str] | None) -> int:
    args = build_parser().parse_args(argv)
    try:
        with use_import_roots(import_roots(args)), \
                allow_python_imports(getattr(args, "allow_python", False)) as notes:
            code: int = args.execute(args)
        sys.stdout.flush()
        for note in dict.fromkeys(notes):
            print(f"fsmcheck: note: {note}", file=sys.stderr)
        return code
    except FsmError as err:
        sys.stdout.flush()
        print(err.render(), file=sys.stderr)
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
