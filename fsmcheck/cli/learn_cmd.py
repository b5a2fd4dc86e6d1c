"""``fsmcheck learn TARGET --spec FILE SPEC``: learn a model of a black box, check it.

The target is a Python factory (``pkg.module:make``) or a program (``--command``). The
learned model (a ``.fsm`` machine, ``-o``) is checked against SPEC: it refines SPEC, or
the shortest behavior SPEC lacks is replayed on the target itself and printed with the
step at which SPEC's set of possible states becomes empty.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import Any

from ..analyses.bisimulation import check_bisimulation
from ..analyses.blackbox import CommandTarget, PythonTarget, QueryCache, Target
from ..analyses.learning import ALGORITHM_NAMES, ALGORITHMS, Learned, learn, replay
from ..analyses.refinement import check_containment, spec_states_along
from ..analyses.testgen import METHOD_NAMES, METHODS
from ..engine.limits import LimitReached
from ..errors import Diagnostic, FsmUsageError
from ..lang.loader import load_file
from ..model.fsm_text import to_fsm_text
from ..model.machine import Machine, Symbol
from ..model.trace import format_symbol
from . import exit_codes, jsonout
from .limits import add_limit_options, limits_of, stopped_text
from .render_cmd import check_writable, write_output
from .table import format_table


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("learn", help="learn a model of an implementation, check it refines SPEC",
                       description="Learn a Mealy machine of a black-box implementation "
                                   "with AALpy (membership queries, and equivalence queries "
                                   "answered by fsmcheck's complete test suites), write it as "
                                   ".fsm and check that it refines SPEC. A counterexample is "
                                   "replayed on the implementation before it is printed.")
    p.add_argument("target", metavar="TARGET", nargs="?",
                   help="a Python factory pkg.module:make: make() returns an object with "
                        "react(inputs) -> outputs, or a callable")
    p.add_argument("--command", metavar="CMD",
                   help="instead of TARGET: a program reading one input symbol per line "
                        "(signals separated by spaces, 'absent') and writing one output "
                        "symbol per line; started anew for every query")
    p.add_argument("--spec", nargs=2, metavar=("FILE", "SPEC"), required=True,
                   help="the specification: its input symbols are the alphabet learned on")
    p.add_argument("-o", "--output", metavar="OUT.fsm", help="write the learned model")
    p.add_argument("--name", default="Learned", help="the learned machine's name")
    p.add_argument("--algorithm", choices=ALGORITHMS, default="lstar",
                   help="AALpy's L* (default) or KV")
    p.add_argument("--method", choices=METHODS, default="w",
                   help="the test suite of the equivalence oracle (default w)")
    p.add_argument("--extra-states", type=int, default=1, metavar="M",
                   help="the oracle's suite is complete for targets of up to M states more "
                        "than the hypothesis (default 1)")
    p.add_argument("--random-tests", type=int, default=1000, metavar="N",
                   help="random tests per equivalence query after the suite (default 1000)")
    p.add_argument("--random-length", type=int, default=64, metavar="L",
                   help="the random part of a random test is 1 to L inputs (default 64)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random tests")
    p.add_argument("--reset", metavar="LINE", dest="reset_line",
                   help="--command: write LINE to start a new run in the same process "
                        "(by default the program is started anew for every query)")
    p.add_argument("--target-timeout", type=float, default=5.0, metavar="SECONDS",
                   help="--command: how long to wait for one output line (default 5)")
    p.add_argument("--format", choices=["text", "json"], default="text")
    add_limit_options(p, states="stop after N membership queries (exit 3)")
    p.set_defaults(execute=execute)


def _target(args: argparse.Namespace) -> Target:
    if (args.target is None) == (args.command is None):
        raise FsmUsageError(Diagnostic("give either TARGET (pkg.module:make) or --command "
                                       "CMD"))
    for name in ("extra_states", "random_tests"):
        if getattr(args, name) < 0:
            raise FsmUsageError(Diagnostic(f"--{name.replace('_', '-')} must be at least 0"))
    if args.random_length < 1 or not args.target_timeout > 0:
        raise FsmUsageError(Diagnostic("--random-length and --target-timeout must be "
                                       "positive"))
    if args.command is not None:
        return CommandTarget(args.command, args.target_timeout, args.reset_line)
    return PythonTarget(args.target)


def execute(args: argparse.Namespace) -> int:
    limits = limits_of(args)
    spec = load_file(args.spec[0]).machine(args.spec[1])
    check_writable(args.output)
    target = _target(args)
    cache = QueryCache(target)
    try:
        learned = learn(cache, spec, algorithm=args.algorithm, method=args.method,
                        extra_states=args.extra_states, random_tests=args.random_tests,
                        random_length=args.random_length, seed=args.seed, name=args.name,
                        limits=limits)
    except LimitReached as stop:
        print(f"fsmcheck: learning stopped: {stopped_text(stop)}", file=sys.stderr)
        return exit_codes.INCONCLUSIVE
    finally:
        target.close()
    if args.output:
        write_output(args.output, to_fsm_text(learned.machine, [
            f"learned by fsmcheck from {target.description}"]), "fsm")
    try:
        return _verdict(args, learned, spec, cache)
    finally:
        target.close()


def _verdict(args: argparse.Namespace, learned: Learned, spec: Machine,
             cache: QueryCache) -> int:
    model = learned.machine
    refines = check_containment(model, spec)
    entry: dict[str, Any] = {"target": cache.target.description, "spec": spec.name,
                             "model": _model_json(learned), "status": refines.status,
                             "message": refines.message}
    lines = [_summary(args, learned, spec)]
    if args.output:
        lines.append(f"    wrote {args.output}")
    verdict = {"holds": "holds", "fails": "FAILS", "unknown": "unknown"}[refines.status]
    lines += [f"{model.name} refines {spec.name} ... {verdict}", f"    {refines.message}"]
    if refines.counterexample is not None:
        inputs = refines.counterexample.inputs
        outputs = replay(cache, inputs, refines.counterexample.outputs)
        lines.append(f"    counterexample, replayed on {cache.target.description}:")
        lines.append(divergence_table(spec, inputs, outputs, "      "))
        entry["counterexample"] = {"steps": [{"input": sorted(x), "output": sorted(y)}
                                             for x, y in zip(inputs, outputs, strict=True)],
                                   "failing_step": refines.failing_step,
                                   "replayed": True}
    elif refines.holds:
        eq = check_bisimulation(model, spec)
        entry["equivalent"] = eq.status
        verdict = {"holds": "holds", "fails": "no", "unknown": "unknown"}[eq.status]
        lines += [f"{model.name} equivalent {spec.name} ... {verdict}", f"    {eq.message}"]
    if args.format == "json":
        jsonout.dump(entry, sys.stdout)
    else:
        print("\n".join(lines))
    return {"holds": exit_codes.OK, "fails": exit_codes.FAILS,
            "unknown": exit_codes.INCONCLUSIVE}[refines.status]


def _summary(args: argparse.Namespace, learned: Learned, spec: Machine) -> str:
    c, n = learned.cache, learned.mealy.size
    oracle = (f"{METHOD_NAMES[args.method].split(' (')[0]} suites with "
              f"{args.extra_states} extra state{'s' if args.extra_states != 1 else ''} and "
              f"{args.random_tests:,} random tests per equivalence query, seed {args.seed}")
    return "\n".join([
        f"learned {learned.machine.name} from {c.target.description}: {n} state"
        f"{'s' if n != 1 else ''} over the {len(learned.mealy.alphabet)} input symbols of "
        f"{spec.name} ({ALGORITHM_NAMES[learned.algorithm]}; {oracle})",
        f"    queries: {learned.membership_queries:,} membership, "
        f"{learned.equivalence_queries:,} equivalence ({learned.tests:,} tests); the target "
        f"ran {c.runs:,} times, {c.steps:,} reactions, in {c.seconds:.2f} s "
        f"({c.hits:,} queries answered from the cache)"])


def _model_json(learned: Learned) -> dict[str, Any]:
    c = learned.cache
    return {"name": learned.machine.name, "states": learned.mealy.size,
            "algorithm": learned.algorithm,
            "membership_queries": learned.membership_queries,
            "equivalence_queries": learned.equivalence_queries, "tests": learned.tests,
            "target_runs": c.runs, "target_reactions": c.steps, "cache_hits": c.hits,
            "target_seconds": round(c.seconds, 3)}


def divergence_table(spec: Machine, inputs: Sequence[Symbol], outputs: Sequence[Symbol],
                     indent: str = "") -> str:
    """The behavior step by step beside the states ``spec`` can be in before each
    reaction, and the step at which that set becomes empty (if it does)."""
    along = spec_states_along(spec, list(zip(inputs, outputs, strict=True)))
    rows = []
    empty_at = None
    for i, (x, y) in enumerate(zip(inputs, outputs, strict=True)):
        rows.append([str(i), format_symbol(x, spec.inputs), format_symbol(y, spec.outputs),
                     "{" + ", ".join(sorted(along[i])) + "}"])
        if empty_at is None and not along[i + 1]:
            empty_at = i
    text = format_table(["step", "input", "output", f"{spec.name} can be in"], rows, indent)
    if empty_at is not None:
        text += (f"\n{indent}at step {empty_at} no state of {spec.name} can react so: its set "
                 "of possible states becomes empty")
    return text
