"""``fsmcheck render FILE MACHINE -o OUT``: the state diagram as .svg, .png, .pdf or .dot;
for a system, its members as boxes wired by their signals (``--flat``: its product).

Also the helpers the picture commands (``render``, ``tree``, ``wave``) share: choosing
the format from ``-o``'s extension, and writing the result.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..analyses.statespace import explored
from ..engine.limits import limit_text
from ..errors import Diagnostic, FsmUsageError, json_too_deep
from ..lang.loader import load_file
from ..model.trace import Trace
from ..render.blocks import system_dot
from ..render.diagram import machine_dot, reachable_dot, render_dot
from ..render.hybrid_diagram import hybrid_dot
from ..render.statechart import statechart_dot
from . import exit_codes
from .limits import add_limit_options, limits_of
from .subject import FILE_HELP, add_machine_argument, subject_name

FORMATS = ("dot", "svg", "png", "pdf")
BINARY = ("png", "pdf")


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("render", help="the state diagram of a machine (.svg .png .pdf .dot)",
                       description="Draw the state diagram of MACHINE: left to right, an "
                                   "arrow into each initial state, edges labelled "
                                   "'guard / outputs'. A system is drawn as a block "
                                   "diagram: one box per member holding its state "
                                   "diagram, arrows for the signals between them, its "
                                   "inputs from the left and outputs to the right (--flat, "
                                   "--reachable and --highlight-trace draw its product "
                                   "machine). SVG, PNG and PDF need Graphviz's 'dot' (or "
                                   "'graphviz-pure' for SVG and PNG); DOT does not.")
    p.add_argument("file", metavar="FILE", help=FILE_HELP)
    add_machine_argument(p)
    p.add_argument("-o", "--output", metavar="OUT",
                   help="output file; its extension (.svg .png .pdf .dot) picks the format "
                        "(default: DOT text on stdout)")
    p.add_argument("--format", choices=FORMATS, default=None,
                   help="the format, when it is not given by OUT's extension")
    p.add_argument("--highlight-trace", metavar="TRACE.json",
                   help="emphasise the states and transitions of a trace (the JSON that "
                        "'fsmcheck run --format json' prints), with step numbers")
    p.add_argument("--reachable", action="store_true",
                   help="draw the reachable states (mode and variable values) instead of "
                        "the modes: useful for systems and machines with variables")
    p.add_argument("--flat", action="store_true",
                   help="for a system: draw its flattened product machine instead of its "
                        "members as boxes wired by their signals")
    add_limit_options(p, states="with --reachable: draw at most N states (default 500; "
                                "exit 3 when cut)", default_states=500)
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    fmt = output_format(args.output, args.format, FORMATS, default="dot")
    check_writable(args.output)
    spec = load_file(args.file)
    name = args.machine
    if name is None and not spec.own and len(spec.hybrids) == 1:
        name = next(iter(spec.hybrids))
    name = subject_name(spec, name, "render")
    if name in spec.hybrids and not (args.reachable or args.highlight_trace):
        dot = hybrid_dot(spec.hybrids[name])  # flows and invariants in the modes
        write_output(args.output, dot if fmt == "dot" else render_dot(dot, fmt), fmt)
        return exit_codes.OK
    hier = spec.hierarchies.get(name)
    if hier is not None and hier.source is not None and not (args.reachable or
                                                              args.highlight_trace):
        dot = statechart_dot(hier.source)  # refinements as clusters (docs/statecharts.md)
        write_output(args.output, dot if fmt == "dot" else render_dot(dot, fmt), fmt)
        return exit_codes.OK
    machine = spec.machine(name)
    system = spec.systems.get(name)
    if system is not None and not (args.flat or args.reachable or args.highlight_trace):
        dot = system_dot(system)  # the members, wired by their signals
        write_output(args.output, dot if fmt == "dot" else render_dot(dot, fmt), fmt)
        return exit_codes.OK
    if args.reachable:
        if args.highlight_trace:
            raise FsmUsageError(Diagnostic("--highlight-trace draws on the modes; it cannot "
                                           "be combined with --reachable"))
        limits = limits_of(args)
        view = reachable_dot(machine, args.max_states, limits)
        write_output(args.output, view.dot if fmt == "dot" else render_dot(view.dot, fmt), fmt)
        if view.truncated:
            assert view.search is not None
            print(f"fsmcheck: cut at {view.states} reachable states by "
                  f"{limit_text(view.limit, limits)}: explored {explored(view.search)} in "
                  f"{view.search.seconds:.2f} s; raise it to draw them all", file=sys.stderr)
            return exit_codes.INCONCLUSIVE
        return exit_codes.OK
    trace = read_trace(args.highlight_trace, machine.name) if args.highlight_trace else None
    dot = machine_dot(machine, trace)
    write_output(args.output, dot if fmt == "dot" else render_dot(dot, fmt), fmt)
    return exit_codes.OK


def output_format(output: str | None, fmt: str | None, allowed: Sequence[str],
                  default: str) -> str:
    """The format named by ``--format``, else by ``-o``'s extension, else ``default``."""
    if output is not None:
        ext = Path(output).suffix.lower().lstrip(".")
        if fmt is None:
            if ext not in allowed:
                what = (f"'.{ext}' is not a supported output format" if ext
                        else "the name has no extension to pick the format by")
                raise FsmUsageError(Diagnostic(
                    f"-o {output}: {what}", None,
                    f"use one of {', '.join('.' + a for a in allowed)}, or give --format"))
            return ext
        if ext in allowed and ext != fmt:
            raise FsmUsageError(Diagnostic(
                f"-o {output} and --format {fmt} disagree", None,
                f"name the file .{fmt}, or drop --format"))
    return fmt or default


def check_writable(output: str | None) -> None:
    """Fail early (before any work) when ``output`` cannot be written."""
    if output is None:
        return
    p = Path(output)
    parent = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise FsmUsageError(Diagnostic(f"cannot write {output}: it is a directory"))
    if not parent.is_dir():
        raise FsmUsageError(Diagnostic(f"cannot write {output}: no directory {parent}"))
    if not os.access(parent, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise FsmUsageError(Diagnostic(f"cannot write {output}: permission denied"))


def write_output(output: str | None, data: str | bytes, fmt: str) -> None:
    """Write ``data`` to the file ``output``, or to stdout when it is None."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    if output is None:
        if fmt in BINARY and sys.stdout.isatty():
            raise FsmUsageError(Diagnostic(f"not writing {fmt.upper()} data to a terminal",
                                           None, f"give -o FILE.{fmt}"))
        sys.stdout.flush()
        sys.stdout.buffer.write(raw)
        sys.stdout.buffer.flush()
        return
    try:
        Path(output).write_bytes(raw)
    except OSError as err:
        raise FsmUsageError(Diagnostic(f"cannot write {output}: "
                                       f"{err.strerror or err}")) from None


def read_trace(path: str, machine: str) -> Trace:
    """A trace from a JSON file: a trace as ``run --format json`` prints it, a
    ``{"traces": [...]}`` with one trace, or a check result (``check``/``refines``
    ``--format json``) whose counterexample belongs to ``machine``."""
    try:
        text = Path(path).read_text(encoding="utf-8")
        data: Any = json.loads(text)
    except OSError as err:
        raise FsmUsageError(Diagnostic(f"cannot read trace: {err.strerror or err}",
                                       path=path)) from None
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        raise FsmUsageError(Diagnostic(f"not a JSON trace: {err}", path=path)) from None
    except RecursionError:
        raise json_too_deep(text, path) from None
    if isinstance(data, dict) and "results" in data and isinstance(data["results"], list):
        found = [r["counterexample"] for r in data["results"]
                 if isinstance(r, dict) and r.get("subject") == machine
                 and "counterexample" in r]
        if not found:
            raise FsmUsageError(Diagnostic(f"no counterexample for {machine} in these "
                                           "results", path=path))
        data = found[0]
    elif isinstance(data, dict) and "counterexample" in data:
        data = data["counterexample"]
    elif isinstance(data, dict) and "traces" in data and isinstance(data["traces"], list):
        if len(data["traces"]) != 1:
            raise FsmUsageError(Diagnostic(
                f"the file holds {len(data['traces'])} traces; highlight one of them",
                path=path, hint="'fsmcheck run --format json' without --all prints one"))
        data = data["traces"][0]
    try:
        return Trace.from_json(data)
    except (KeyError, TypeError, ValueError, AttributeError) as err:
        raise FsmUsageError(Diagnostic(
            f"not a trace (expected {{\"steps\": [...], \"final\": ...}}): "
            f"{type(err).__name__} {err}", path=path)) from None
