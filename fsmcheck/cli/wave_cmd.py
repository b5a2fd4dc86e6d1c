"""``fsmcheck wave FILE MACHINE (--inputs SEQ | --steps N) -o OUT``: a timing diagram.

``--steps N`` without inputs draws N random reactions: in each, every input signal is
present with probability 1/2, drawn from ``random.Random(seed)`` (``--seed``, default 0),
and a non-deterministic machine's choices are drawn from the same seed. The same seed
gives the same picture everywhere.
"""

from __future__ import annotations

import argparse
import io
import random
import sys

from ..analyses.simulate import NondeterministicRunError, random_trace, run
from ..errors import Diagnostic, FsmUsageError
from ..lang.loader import load_file
from ..model.machine import Machine, Symbol
from ..model.signals import groups, signal_of
from ..model.trace import Trace, format_symbol
from ..render.wave import Wave, to_svg, wave_of_trace, wavedrom_text, write_vcd
from . import exit_codes
from .render_cmd import check_writable, output_format, write_output
from .run_cmd import read_sequence
from .subject import FILE_HELP, add_machine_argument, subject_name

FORMATS = ("svg", "vcd", "json")


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("wave", help="a timing diagram of a run (.svg .vcd .json WaveDrom)",
                       description="Draw a run of MACHINE as waveforms: one row per signal "
                                   "(high when present), a row for the state, a reaction "
                                   "axis. .svg is drawn by fsmcheck, .vcd opens in "
                                   "GTKWave, .json is WaveDrom.")
    p.add_argument("file", metavar="FILE", help=FILE_HELP)
    add_machine_argument(p)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--inputs", metavar="SEQ",
                   help='reactions separated by ";", e.g. "timeR; timeR isCar; absent"')
    g.add_argument("--inputs-file", metavar="F",
                   help="one reaction per line, or a CSV file (.csv) of 0/1 cells")
    g.add_argument("--steps", type=int, metavar="N",
                   help="N random reactions: each input present with probability 1/2 "
                        "(an enumerated one with a random value), "
                        "drawn from --seed")
    p.add_argument("--seed", type=int, default=None, metavar="N",
                   help="seed for --steps' inputs and for a non-deterministic machine's "
                        "choices (default 0 with --steps)")
    p.add_argument("--signals", metavar="A,B,C",
                   help="the signal (and variable) rows to draw, in this order "
                        "(default: inputs, outputs, variables; the state row is always "
                        "first)")
    p.add_argument("-o", "--output", metavar="OUT",
                   help="output file: .svg, .vcd or .json (default: WaveDrom JSON on stdout)")
    p.add_argument("--format", choices=FORMATS, default=None,
                   help="the format, when it is not given by OUT's extension")
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    fmt = output_format(args.output, args.format, FORMATS, default="json")
    check_writable(args.output)
    if args.steps is not None and args.steps < 1:
        raise FsmUsageError(Diagnostic(f"--steps must be at least 1, got {args.steps}"))
    spec = load_file(args.file)
    machine = spec.machine(subject_name(spec, args.machine, "wave", "draw"))
    signals = None
    if args.signals is not None:
        signals = [s.strip() for s in args.signals.split(",") if s.strip()]
        if not signals:
            raise FsmUsageError(Diagnostic("--signals names no signal"))
    trace = _trace(args, machine)
    wave = wave_of_trace(machine, trace, signals)
    if fmt == "svg":
        data = to_svg(wave)
    elif fmt == "json":
        data = wavedrom_text(wave)
    else:
        data = vcd_text(wave)
    write_output(args.output, data, fmt)
    if trace.blocked:
        b = trace.blocked
        print(f"fsmcheck: the run is blocked at step {b.step} (in {b.state} on "
              f"{format_symbol(b.input, machine.inputs)}): {b.reason}; the picture shows "
              f"the {len(trace.steps)} reactions before", file=sys.stderr)
        return exit_codes.FAILS
    return exit_codes.OK


def vcd_text(wave: Wave) -> str:
    """The VCD of ``wave`` as text."""
    buf = io.StringIO()
    write_vcd(wave, buf)
    return buf.getvalue()


def random_inputs(machine: Machine, steps: int, seed: int) -> list[Symbol]:
    """``steps`` input symbols, each input present with probability 1/2 (an enumerated
    one then with a value drawn uniformly)."""
    rng = random.Random(seed)
    enums = groups(machine.inputs)
    pure = [n for n in machine.inputs if signal_of(n) not in enums]

    def draw() -> Symbol:
        present = [n for n in pure if rng.random() < 0.5]
        present += [rng.choice(values) for values in enums.values() if rng.random() < 0.5]
        return frozenset(present)

    return [draw() for _ in range(steps)]


def _trace(args: argparse.Namespace, machine: Machine) -> Trace:
    if args.steps is not None:
        seed = 0 if args.seed is None else args.seed
        return random_trace(machine, random_inputs(machine, args.steps, seed), seed)
    inputs = read_sequence(args, machine)
    if args.seed is not None:
        return random_trace(machine, inputs, args.seed)
    try:
        return run(machine, inputs)
    except NondeterministicRunError as err:
        raise FsmUsageError(Diagnostic(
            f"{machine.name} is not deterministic on this input: {err}", None,
            "give --seed N to draw its choices")) from None
