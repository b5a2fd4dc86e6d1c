"""``fsmcheck refines FILE IMPL SPEC``: is IMPL a refinement of SPEC?"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Mapping
from typing import Any

from ..analyses.bisimulation import check_bisimulation
from ..analyses.refinement import check_containment
from ..analyses.simulation import check_simulation
from ..errors import Diagnostic, FsmUsageError, did_you_mean
from ..lang.loader import Spec, load_file
from ..model.machine import Machine
from ..model.trace import Trace
from ..results import Status
from . import exit_codes
from .limits import add_limit_options, limits_of
from .run_cmd import add_changes_option, format_trace
from .subject import FILE_HELP

_RELATIONS = {"trace": "trace containment", "simulation": "simulation",
              "bisimulation": "bisimulation"}


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("refines", help="is IMPL a refinement of SPEC?",
                       description="Decide whether IMPL refines SPEC: type refinement, then "
                                   "trace containment (default), simulation (SPEC simulates "
                                   "IMPL) or bisimulation. A failure prints the "
                                   "implementation's counterexample trace.")
    p.add_argument("file", metavar="FILE", help=FILE_HELP)
    p.add_argument("impl", metavar="IMPL", help="the implementation: a machine of FILE")
    p.add_argument("spec", metavar="SPEC",
                   help="the specification: a machine of FILE or of a file it imports")
    p.add_argument("--relation", choices=list(_RELATIONS), default="trace")
    p.add_argument("--format", choices=["text", "json"], default="text")
    p.add_argument("--show-relation", action="store_true",
                   help="with --relation simulation: print the greatest simulation relation")
    add_changes_option(p)
    add_limit_options(p, states="stop after N explored pairs, or N states of each machine "
                                "for bisimulation (verdict unknown, exit 3)")
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    limits = limits_of(args)
    if args.show_relation and args.relation != "simulation":
        raise FsmUsageError(Diagnostic("--show-relation needs --relation simulation"))
    spec_file = load_file(args.file)
    impl, spec = spec_file.machine(args.impl), _specification(spec_file, args.spec)
    entry: dict[str, Any] = {"file": args.file, "subject": impl.name,
                             "check": f"refines {spec.name}", "relation": args.relation}
    relation: list[tuple[str, str]] | None = None
    trace: Trace | None = None
    trace_machine = impl
    statistics: Mapping[str, Any] | None
    if args.relation == "trace":
        r = check_containment(impl, spec, limits)
        status, message, trace, statistics = r.status, r.message, r.counterexample, \
            r.statistics
        if r.type_errors:
            entry["type_errors"] = list(r.type_errors)
        if r.failing_step is not None:
            entry["failing_step"] = r.failing_step
            entry["spec_states_before"] = list(r.states_before)
    elif args.relation == "simulation":
        s = check_simulation(impl, spec, all_pairs=args.show_relation, limits=limits)
        status, message, trace, statistics = s.status, s.message, s.counterexample, \
            s.statistics
        if s.pair is not None:
            entry["pair"] = list(s.pair)
            entry["spec_states"] = list(s.spec_states)
        if args.show_relation and s.status == "holds":
            relation = sorted(s.relation, key=lambda pq: (impl.states.index(pq[0]),
                                                          spec.states.index(pq[1])))
            entry["simulation_relation"] = [list(pq) for pq in relation]
    else:
        b = check_bisimulation(impl, spec, limits)
        status, message, trace, statistics = b.status, b.message, b.counterexample, \
            b.statistics
        if b.trace_of is not None:
            entry["trace_of"] = b.trace_of
            trace_machine = impl if b.trace_of == impl.name else spec
    entry["status"] = status
    entry["message"] = message
    if trace is not None:
        entry["counterexample"] = trace.to_json()
    if statistics is not None:
        entry["statistics"] = dict(statistics)
    if args.format == "json":
        json.dump(entry, sys.stdout, indent=2)
        print()
    else:
        print(_text(impl, spec, args.relation, status, message, trace, trace_machine,
                    relation))
    return {"holds": exit_codes.OK, "fails": exit_codes.FAILS,
            "unknown": exit_codes.INCONCLUSIVE}[status]


def _specification(spec_file: Spec, name: str) -> Machine:
    """The machine SPEC names, looked up in FILE and the files it imports; when it is
    not there, the error says how to bring another file's machine in (``import``)."""
    if name in spec_file.machines:
        return spec_file.machines[name]
    known = sorted(spec_file.machines)
    other = (f"'import \"{os.path.relpath(name, os.path.dirname(spec_file.path) or '.')}\"'"
             if name.endswith(".fsm") else "'import \"other.fsm\"'")  # relative to FILE
    hint = did_you_mean(name, known) or (
        f"SPEC is a machine of {spec_file.path} or of a file it imports: to refine a "
        f"machine of another file, add {other} at the top of {spec_file.path}")
    raise FsmUsageError(Diagnostic(f"no machine '{name}' in {spec_file.path} or the files "
                                   "it imports", None, hint))


def _text(impl: Machine, spec: Machine, relation_kind: str, status: Status, message: str,
          trace: Trace | None, trace_machine: Machine,
          relation: list[tuple[str, str]] | None) -> str:
    verdict = {"holds": "holds", "fails": "FAILS", "unknown": "unknown"}[status]
    lines = [f"{impl.name} refines {spec.name} ({_RELATIONS[relation_kind]}) ... {verdict}",
             f"    {message}"]
    if trace is not None:
        lines.append(f"    counterexample (a trace of {trace_machine.name}):")
        lines.append(format_trace(trace_machine, trace, indent="      "))
    if relation is not None:
        lines.append(f"    greatest simulation relation ({impl.name} state <= "
                     f"{spec.name} state):")
        lines.extend(f"      {p} <= {s}" for p, s in relation)
    return "\n".join(lines)
