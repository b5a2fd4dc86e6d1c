"""``fsmcheck run FILE MACHINE --inputs SEQ``: the trace of a machine on an input sequence."""

from __future__ import annotations

import argparse
import csv
import sys

from ..analyses.simulate import NondeterministicRunError, all_traces, random_trace, run
from ..errors import Diagnostic, FsmUsageError
from ..lang.loader import load_file
from ..model.machine import Machine, ProductState, Symbol
from ..model.system import System
from ..model.trace import Trace, format_symbol, trace_table
from . import exit_codes, jsonout, terminal
from .inputs import parse_inputs, read_inputs_file, validate_inputs
from .subject import FILE_HELP, add_machine_argument, subject_name
from .table import format_table, only_changes


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("run", help="the trace of a machine on an input sequence",
                       description="Simulate MACHINE on an input sequence and print its "
                                   "trace: step, state, input, output, variables.")
    p.add_argument("file", metavar="FILE", help=FILE_HELP)
    add_machine_argument(p)
    add_input_arguments(p)
    add_changes_option(p)
    choice = p.add_mutually_exclusive_group()
    choice.add_argument("--all", action="store_true",
                        help="non-deterministic machine: every trace (see --max-traces)")
    choice.add_argument("--seed", type=int, default=None, metavar="N",
                        help="non-deterministic machine: one trace, choices drawn from seed N")
    p.add_argument("--max-traces", type=int, default=1000, metavar="N",
                   help="with --all: print at most N traces (default 1000)")
    p.add_argument("--format", choices=["text", "json", "csv", "vcd"], default="text",
                   help="vcd: a Value Change Dump for GTKWave (one trace)")
    p.set_defaults(execute=execute)


def add_changes_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--changes", action="store_true",
                   help="in a trace, write '·' for what did not change since the row above "
                        "(a system's member states one by one; only the variables that "
                        "changed)")


def add_input_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--inputs", metavar="SEQ",
                   help='reactions separated by ";", e.g. "timeR; timeR isCar; absent"')
    g.add_argument("--inputs-file", metavar="F",
                   help="one reaction per line, or a CSV file (.csv) of 0/1 cells")


def read_sequence(args: argparse.Namespace, machine: Machine) -> list[Symbol]:
    inputs = (parse_inputs(args.inputs) if args.inputs is not None
              else read_inputs_file(args.inputs_file))
    validate_inputs(machine, inputs)
    return inputs


def execute(args: argparse.Namespace) -> int:
    if args.max_traces < 1:
        raise FsmUsageError(Diagnostic(f"--max-traces must be at least 1, got {args.max_traces}"))
    spec = load_file(args.file)
    machine = spec.machine(subject_name(spec, args.machine, "run"))
    inputs = read_sequence(args, machine)
    if args.all and args.format == "vcd":
        raise FsmUsageError(Diagnostic("--format vcd writes one trace, and --all asks for "
                                       "every trace", None, "use --seed N for one trace"))
    if args.all:
        traces, truncated = all_traces(machine, inputs, args.max_traces)
        print_traces(machine, traces, truncated, args.format)
        return exit_codes.FAILS if all(t.blocked for t in traces) else exit_codes.OK
    if args.seed is not None:
        trace = random_trace(machine, inputs, args.seed)
    else:
        try:
            trace = run(machine, inputs)
        except NondeterministicRunError as err:
            count, more = all_traces(machine, inputs, 1000)
            n = f"{len(count)}{' or more' if more else ''}"
            raise FsmUsageError(Diagnostic(
                f"{machine.name} is not deterministic: {err}", None,
                f"it has {n} traces on this input: use --all to list them, or --seed N "
                "to draw one")) from None
    print_traces(machine, [trace], False, args.format, single=True)
    return exit_codes.FAILS if trace.blocked else exit_codes.OK


def print_traces(machine: Machine, traces: list[Trace], truncated: bool, fmt: str,
                 single: bool = False) -> None:
    if fmt == "json":
        if single:
            jsonout.dump(traces[0].to_json(), sys.stdout)
        else:
            jsonout.dump({"traces": [t.to_json() for t in traces], "truncated": truncated},
                         sys.stdout)
        return
    if fmt == "csv":
        write_csv(machine, traces, single)
        return
    if fmt == "vcd":
        from ..render.wave import wave_of_trace, write_vcd

        write_vcd(wave_of_trace(machine, traces[0]), sys.stdout)
        return
    for k, t in enumerate(traces):
        if not single:
            print(f"trace {k + 1} of {len(traces)}{'+' if truncated else ''}:")
        print(format_trace(machine, t))
        if not single and k + 1 < len(traces):
            print()
    if truncated:
        print(f"(more traces exist; raise --max-traces above {len(traces)} to see them)")


def format_trace(machine: Machine | System, trace: Trace, indent: str = "") -> str:
    """The trace of ``machine`` (or of a system, its variables ``member.variable``) as a
    table, then the final state (and why it stopped, if it did)."""
    names = [v.name for v in machine.variables]
    header = ["step", "state", "input", "output"] + (["vars"] if names else [])
    rows = trace_table(trace, names, machine.inputs, machine.outputs)
    if terminal.changes_only() and len(rows) > 1:
        rows = only_changes(rows, 1, 4 if names else None)
    out = [format_table(header, rows, indent)] if rows else [f"{indent}(no reactions)"]
    if isinstance(trace.final, ProductState):  # a system: say whose states the tuples hold
        out.insert(0, f"{indent}state = ({', '.join(m for m, _s in trace.final.parts)})")
    final = trace.final
    if trace.final_vars:
        final += " with " + ", ".join(f"{k}={str(v).lower()}" for k, v in trace.final_vars)
    if trace.blocked:
        b = trace.blocked
        out.append(f"{indent}blocked at step {b.step}: in {b.state} on "
                   f"{format_symbol(b.input, machine.inputs)}: {b.reason}")
    else:
        out.append(f"{indent}final: {final}")
    if trace.loop_start is not None:
        out.append(f"{indent}the loop starts again at step {trace.loop_start}")
    return "\n".join(out)


def write_csv(machine: Machine, traces: list[Trace], single: bool) -> None:
    w = csv.writer(sys.stdout, lineterminator="\n")
    names = [v.name for v in machine.variables]
    w.writerow((["trace"] if not single else []) + ["step", "state", *machine.inputs,
                                                    *machine.outputs, *names])
    for k, t in enumerate(traces):
        for i, s in enumerate(t.steps):
            vals = dict(s.vars)
            w.writerow(([str(k + 1)] if not single else []) + [
                str(i), s.state,
                *("1" if n in s.input else "0" for n in machine.inputs),
                *("1" if n in s.output else "0" for n in machine.outputs),
                *(str(vals[n]).lower() for n in names),
            ])
