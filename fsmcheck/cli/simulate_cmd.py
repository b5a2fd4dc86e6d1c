"""``fsmcheck simulate FILE NAME --until T``: a hybrid automaton's run, with exact event
times for constant rates; ``-o run.svg|png`` plots it, ``-o run.csv`` writes it."""

from __future__ import annotations

import argparse
from fractions import Fraction
from pathlib import Path

from ..errors import Diagnostic, FsmUsageError, did_you_mean
from ..hybrid.simulate import HybridRun, Segment, simulate, time_text
from ..hybrid.zeno import analyse_zeno, level_bounds
from ..lang.loader import load_file
from ..render.hybrid_plot import jump_wave, plot_run, run_csv
from ..render.wave import to_svg
from . import exit_codes
from .render_cmd import check_writable, write_output


def _number(text: str) -> Fraction:
    try:
        value = Fraction(text)
    except (ValueError, ZeroDivisionError):
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must not be negative: {text}")
    return value


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("simulate", help="a hybrid automaton's run (exact event times)",
                       description="Simulate the hybrid automaton NAME of FILE from its "
                                   "initial state up to time T (or --max-jumps jumps) and "
                                   "print its mode visits; -o writes a plot (.svg, .png) or "
                                   "the run as CSV.")
    p.add_argument("file", metavar="FILE", help="the .fsm file")
    p.add_argument("name", metavar="NAME", help="a hybrid automaton of FILE")
    p.add_argument("--until", type=_number, required=True, metavar="T",
                   help="the time bound")
    p.add_argument("--max-jumps", type=int, default=1000, metavar="N",
                   help="stop after N jumps (default 1000)")
    p.add_argument("--regularize", type=_number, default=None, metavar="EPS",
                   help="every mode lasts at least EPS (temporal regularisation)")
    p.add_argument("-o", "--output", default=None, metavar="OUT",
                   help="write a plot (OUT.svg, OUT.png) or the run (OUT.csv)")
    p.add_argument("--wave", default=None, metavar="OUT.svg",
                   help="write the jumps as a timing diagram: the mode, the time and the "
                        "output signals present at each jump")
    p.add_argument("--events", default="", metavar="EVENTS",
                   help="instants at which input signals are present, e.g. "
                        "'1.5: a, b; 3: c' (absent at every other instant)")
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    spec = load_file(args.file)
    automaton = spec.hybrids.get(args.name)
    if automaton is None:
        hint = did_you_mean(args.name, spec.hybrids) or (
            f"{args.name} is a finite-state machine: use 'fsmcheck run'"
            if args.name in spec.machines else
            f"the hybrid automata of {args.file} are {', '.join(spec.hybrids)}"
            if spec.hybrids else f"{args.file} defines no hybrid automaton")
        raise FsmUsageError(Diagnostic(f"no hybrid automaton '{args.name}' in {args.file}",
                                       None, hint))
    if args.regularize is not None:
        if args.regularize <= 0:
            raise FsmUsageError(Diagnostic("--regularize needs a positive minimum dwell time"))
        automaton = automaton.regularized(args.regularize)
    fmt = Path(args.output).suffix.lstrip(".").lower() if args.output else None
    if fmt not in (None, "svg", "png", "csv"):
        raise FsmUsageError(Diagnostic(f"cannot write .{fmt}: -o takes .svg, .png or .csv"))
    check_writable(args.output)
    if args.wave is not None and not args.wave.endswith(".svg"):
        raise FsmUsageError(Diagnostic(f"cannot write {args.wave}: --wave writes .svg"))
    check_writable(args.wave)
    events = parse_events(args.events, automaton.inputs)
    run = simulate(automaton, args.until, max(1, args.max_jumps), events)
    if args.wave is not None:
        write_output(args.wave, to_svg(jump_wave(run)), "svg")
    if fmt in ("svg", "png"):
        report = analyse_zeno(automaton)
        zeno = report.zeno_time if report.zeno and report.zeno_time is not None and \
            report.zeno_time <= args.until else None
        write_output(args.output, plot_run(run, fmt, zeno), fmt)
    elif fmt == "csv":
        write_output(args.output, run_csv(run), "csv")
    print(format_run(run))
    if args.regularize is not None:  # what the minimum dwell time does to the levels
        for line in level_bounds(automaton, run):
            print(f"  up to t = {time_text(run.end, run.exact)}: {line}")
    return exit_codes.OK


def parse_events(text: str, inputs: tuple[str, ...]) -> list[tuple[Fraction, frozenset[str]]]:
    """``'1.5: a, b; 3: c'`` as instants and the input signals present at each."""
    out: list[tuple[Fraction, frozenset[str]]] = []
    for part in filter(None, (p.strip() for p in text.split(";"))):
        when, _, names = part.partition(":")
        try:
            t = _number(when.strip())
        except argparse.ArgumentTypeError as err:
            raise FsmUsageError(Diagnostic(f"--events: {err} in {part!r}")) from None
        signals = frozenset(filter(None, (n.strip() for n in names.split(","))))
        for s in sorted(signals - set(inputs)):
            raise FsmUsageError(Diagnostic(f"--events: '{s}' is not an input signal", None,
                                           did_you_mean(s, inputs) or (
                                               "the inputs are " + ", ".join(inputs)
                                               if inputs else "the automaton has no input")))
        out.append((t, signals))
    return out


MAX_SHOWN = 24  # visits printed; a longer run shows its first and last ones


def format_run(run: HybridRun) -> str:
    """One line per mode visit: its interval, the values at entry, the jump that ends it."""
    a = run.automaton
    exact = run.exact
    lines = [f"{a.name}: {'exact (closed form)' if exact else 'numerical (solve_ivp)'}, "
             f"{run.jumps} jumps; {run.reason}"]
    shown: list[Segment | None] = list(run.segments)
    if len(shown) > MAX_SHOWN:
        shown = [*shown[:MAX_SHOWN - 4], None, *shown[-4:]]
    for seg in shown:
        if seg is None:
            lines.append(f"  ... {len(run.segments) - MAX_SHOWN + 3} visits not shown "
                         "(-o run.csv has them all)")
            continue
        values = ", ".join(f"{v} = {time_text(x, exact)}"
                           for v, x in zip(a.variables, seg.entry, strict=True))
        end = f"line {seg.jump.line}: -> {seg.jump.target}" if seg.jump else "end"
        outs = f" / {', '.join(seg.jump.outputs)}" if seg.jump and seg.jump.outputs else ""
        lines.append(f"  [{time_text(seg.start, exact)}, {time_text(seg.end, exact)}] "
                     f"{seg.mode}: {values}  ({end}{outs})")
    return "\n".join(lines)
