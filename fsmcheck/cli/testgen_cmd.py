"""``fsmcheck testgen FILE SPEC``: a complete test suite (W, Wp or HSI method).

The suite is printed as text (one test per line, in the ``--inputs`` syntax), as JSON
(each test the specification's trace, in the trace shape of docs/cli.md), written as a
directory of logs that ``fsmcheck conform`` reads (one CSV or JSON-lines file per test:
the reactions the specification expects), or as a pytest file that drives a Python
implementation (``-o FILE.py --target pkg.module:make``).
"""

from __future__ import annotations

import argparse
import csv
import io
import re
import sys
from pathlib import Path
from typing import Any

from ..analyses.testgen import METHOD_NAMES, METHODS, Suite, generate_suite
from ..engine.limits import LimitReached
from ..errors import Diagnostic, FsmUsageError
from ..lang.loader import load_file
from ..model.machine import Symbol
from ..model.trace import Trace, format_symbol
from . import exit_codes, jsonout
from .limits import add_limit_options, limits_of, stopped_text
from .render_cmd import check_writable, write_output

TARGET = re.compile(r"[A-Za-z_][\w]*(\.[A-Za-z_][\w]*)*:[A-Za-z_][\w]*\Z")


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("testgen", help="a complete test suite for SPEC (W, Wp, HSI)",
                       description="Generate a test suite that finds every implementation "
                                   "with at most M more states than the minimal SPEC that "
                                   "does not conform to it (m-completeness). SPEC must be "
                                   "deterministic and receptive.")
    p.add_argument("file", metavar="FILE", help="the .fsm file")
    p.add_argument("spec", metavar="SPEC", help="the machine of FILE to test against")
    p.add_argument("--method", choices=METHODS, default="w",
                   help="w: Chow's W-method; wp: Fujiwara's partial W; hsi: harmonised "
                        "state identifiers (default w)")
    p.add_argument("--extra-states", type=int, default=0, metavar="M",
                   help="the implementation may have up to M more states than the minimal "
                        "SPEC (default 0); the suite grows by a factor of the number of "
                        "input symbols per extra state")
    p.add_argument("--format", choices=["text", "json", "csv", "jsonl"], default="text",
                   help="csv, jsonl: one log per test, written into the directory -o DIR")
    p.add_argument("-o", "--output", metavar="OUT",
                   help="write to OUT (a directory for csv and jsonl; FILE.py with "
                        "--target: a pytest file)")
    p.add_argument("--target", metavar="pkg.module:make",
                   help="with -o FILE.py: the factory the pytest file calls for a fresh "
                        "implementation per test (an object with react(inputs) -> outputs, "
                        "or a callable)")
    add_limit_options(p, states="stop after N reachable states of SPEC (exit 3)")
    p.set_defaults(execute=execute)


def _validate(args: argparse.Namespace) -> None:
    if args.extra_states < 0:
        raise FsmUsageError(Diagnostic(f"--extra-states must be at least 0, got "
                                       f"{args.extra_states}"))
    python = args.output is not None and args.output.endswith(".py")
    if args.target is not None and not python:
        raise FsmUsageError(Diagnostic("--target goes with -o FILE.py (a pytest file)"))
    if python:
        if args.target is None:
            raise FsmUsageError(Diagnostic("-o FILE.py writes a pytest file, which needs "
                                           "--target pkg.module:make"))
        if not TARGET.match(args.target):
            raise FsmUsageError(Diagnostic(f"--target must look like pkg.module:make, got "
                                           f"{args.target!r}"))
    if args.format in ("csv", "jsonl"):
        if args.output is None:
            raise FsmUsageError(Diagnostic(f"--format {args.format} writes one log per "
                                           "test", None, "give -o DIR"))
        out = Path(args.output)
        if out.exists() and not out.is_dir():
            raise FsmUsageError(Diagnostic(f"cannot write logs into {args.output}: it is "
                                           "not a directory"))
    elif not python:
        check_writable(args.output)


def execute(args: argparse.Namespace) -> int:
    _validate(args)
    limits = limits_of(args)
    machine = load_file(args.file).machine(args.spec)
    try:
        suite = generate_suite(machine, args.method, args.extra_states, limits)
    except LimitReached as stop:
        print(f"fsmcheck: no suite for {machine.name}: {stopped_text(stop)}",
              file=sys.stderr)
        return exit_codes.INCONCLUSIVE
    traces = suite.traces()  # each test replayed through the simulator
    if args.output is not None and args.output.endswith(".py"):
        write_output(args.output, pytest_file(suite, traces, args.target, args.file), "py")
        print(summary(suite))
        print(f"    wrote {args.output}: pytest drives {args.target}")
    elif args.format in ("csv", "jsonl"):
        written = write_logs(suite, traces, Path(args.output), args.format)
        print(summary(suite))
        print(f"    wrote {written} logs into {args.output}/ (fsmcheck conform FILE "
              f"{machine.name} LOG checks one)")
    elif args.format == "json":
        write_output(args.output, jsonout.dumps(suite_json(suite, traces)) + "\n", "json")
    else:
        write_output(args.output, suite_text(suite, traces) + "\n", "txt")
    return exit_codes.OK


def _plural(n: int, word: str) -> str:
    return f"{n:,} {word}{'' if n == 1 else 's'}"


def summary(suite: Suite) -> str:
    """The suite's size beside the method's bound, and what it is complete for."""
    tests, length = suite.size
    bound_tests, bound_length = suite.bound
    n, p, k = suite.mealy.size, len(suite.mealy.alphabet), suite.extra_states
    return "\n".join([
        f"{suite.machine.name}: {METHOD_NAMES[suite.method]}, "
        f"{_plural(k, 'extra state')}: {_plural(tests, 'test')}, total length {length:,}",
        f"    complete for implementations of up to {_plural(n + k, 'state')}: the minimal "
        f"specification has {_plural(n, 'state')} ({suite.reachable_states:,} reachable), "
        f"{_plural(p, 'input symbol')}",
        f"    bound: at most {bound_tests:,} tests, total length {bound_length:,} "
        f"(n·(n-1)·Σ p^i for i ≤ {k + 1}, each at most 2n+{k}-1 long)"])


def _inputs_text(inputs: tuple[Symbol, ...], order: tuple[str, ...]) -> str:
    return "; ".join(format_symbol(x, order) for x in inputs)


def suite_text(suite: Suite, traces: list[Trace]) -> str:
    order = suite.machine.inputs
    width = len(str(len(traces)))
    lines = [summary(suite)]
    lines += [f"{i:>{width}}: {_inputs_text(t.inputs, order)}"
              for i, t in enumerate(traces, start=1)]
    return "\n".join(lines)


def suite_json(suite: Suite, traces: list[Trace]) -> dict[str, Any]:
    tests, length = suite.size
    bound_tests, bound_length = suite.bound
    return {"machine": suite.machine.name, "method": suite.method,
            "extra_states": suite.extra_states, "states": suite.mealy.size,
            "reachable": suite.reachable_states, "input_symbols": len(suite.mealy.alphabet),
            "size": {"tests": tests, "length": length},
            "bound": {"tests": bound_tests, "length": bound_length},
            "tests": [t.to_json() for t in traces]}


def write_logs(suite: Suite, traces: list[Trace], out: Path, fmt: str) -> int:
    """One log per test, ``test_0001.csv`` (or ``.jsonl``): the reactions the
    specification expects, in the formats ``fsmcheck conform`` reads."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        width = max(4, len(str(len(traces))))
        for i, trace in enumerate(traces, start=1):
            path = out / f"test_{i:0{width}}.{fmt}"
            path.write_text(log_text(suite, trace, fmt), encoding="utf-8")
    except OSError as err:
        raise FsmUsageError(Diagnostic(f"cannot write logs into {out}: "
                                       f"{err.strerror or err}")) from None
    return len(traces)


def log_text(suite: Suite, trace: Trace, fmt: str) -> str:
    if fmt == "jsonl":
        return "".join(jsonout.dumps({"input": sorted(s.input), "output": sorted(s.output)})
                       + "\n" for s in trace.steps)
    signals = (*suite.machine.inputs, *suite.machine.outputs)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(signals)
    for s in trace.steps:
        present = s.input | s.output
        w.writerow(["1" if name in present else "0" for name in signals])
    return buf.getvalue()


def pytest_file(suite: Suite, traces: list[Trace], target: str, file: str) -> str:
    """A pytest module that runs every test on a fresh implementation from ``target``
    and fails at the first test whose outputs are not the specification's."""
    tests = [[(sorted(s.input), sorted(s.output)) for s in t.steps] for t in traces]
    n, k = suite.mealy.size, suite.extra_states
    header = (f'"""Generated by fsmcheck testgen: the {METHOD_NAMES[suite.method]} suite for '
              f"{suite.machine.name} ({file}),\n{_plural(k, 'extra state')}, "
              f"{_plural(len(tests), 'test')}.\n\n"
              "Each test makes a fresh implementation with the factory and applies one input\n"
              "sequence; the implementation passes when it reacts with the specification's\n"
              f"outputs. An implementation of at most {_plural(n + k, 'state')} that passes "
              "every test\nis equivalent to the specification.\n\"\"\"\n")
    body = f'''
import importlib

TARGET = {target!r}
TESTS = [
{"".join(f"    {t!r},{chr(10)}" for t in tests)}]


def _factory():
    module, _, name = TARGET.partition(":")
    return getattr(importlib.import_module(module), name)


def _react(impl, inputs):
    react = getattr(impl, "react", None)
    return set(react(inputs) if react is not None else impl(inputs))


def test_conforms_to_{suite.machine.name.lower()}():
    make = _factory()
    for number, test in enumerate(TESTS, start=1):
        impl = make()
        for step, (inputs, expected) in enumerate(test):
            got = _react(impl, frozenset(inputs))
            if got != set(expected):
                applied = "; ".join(" ".join(x) or "absent" for x, _y in test[:step + 1])
                raise AssertionError(
                    f"test {{number}} of {{len(TESTS)}}, step {{step}}: on input "
                    f"{{sorted(inputs)}} the specification outputs {{sorted(expected)}}, "
                    f"{{TARGET}} gave {{sorted(got)}} (inputs: {{applied}})")
'''
    return header + body
