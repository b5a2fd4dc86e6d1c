"""``fsmcheck explore FILE [MACHINE] [-o OUT.html]``: the interactive trace explorer.

Without MACHINE the subject is the file's only system, else its only machine (or the
subject of the counterexamples given). Without ``-o`` the page is ``NAME.html`` in the
current directory, NAME the subject's (``-o -`` writes it to stdout).

Exit code 1 when a check asked for with ``--check`` or ``--all-failures`` fails, else 3
when ``--max-states``, ``--timeout`` or ``--max-memory`` ended the exploration
(the page is written all the same).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

from ..analyses.statespace import subject_of
from ..checks import CheckOutcome, NotImplementedCheck, run_check, run_checks
from ..engine.limits import use_limits
from ..errors import Diagnostic, FsmUsageError, json_too_deep
from ..explorer import DEFAULT_MAX_STATES, TraceInput, build_data, page_of
from ..lang.loader import Spec, load_file
from ..lang.lower import CheckSpec
from ..model import expr as E
from . import exit_codes
from .limits import add_limit_options, limits_of
from .render_cmd import check_writable, write_output
from .subject import FILE_HELP, add_machine_argument, subject_name
from .terminal import verbosity


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("explore", help="a self-contained HTML page to step through a "
                                       "machine, a system or a counterexample",
                       description="Write one HTML file (no network, no server) with the "
                                   "state diagrams, input toggles, history, trace table, "
                                   "waveform and watch expressions of MACHINE.")
    p.add_argument("file", metavar="FILE", help=FILE_HELP)
    add_machine_argument(p)
    p.add_argument("-o", "--output", metavar="OUT.html",
                   help="the page to write (default: NAME.html in the current directory, "
                        "NAME the subject's; '-' for stdout)")
    p.add_argument("--trace", action="append", default=[], metavar="FILE.json",
                   help="a trace to replay: 'run --format json' output, an exported trace, "
                        "or a 'check --format json' result (its counterexamples); "
                        "may be repeated")
    p.add_argument("--check", action="append", type=int, default=[], metavar="LINE",
                   help="run the check on line LINE of FILE and embed its counterexample "
                        "(or witness); may be repeated")
    p.add_argument("--all-failures", action="store_true",
                   help="run every check of FILE and embed the counterexamples of those "
                        "that fail")
    add_limit_options(p, states=f"explore at most N reachable states (default "
                                f"{DEFAULT_MAX_STATES:,}); the page says when the bound is "
                                "reached (exit 3)", default_states=DEFAULT_MAX_STATES)
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    if args.output not in (None, "-") and \
            Path(args.output).suffix.lower() not in (".html", ".htm"):
        raise FsmUsageError(Diagnostic(f"-o {args.output}: the explorer is an .html file"))
    if args.output != "-":
        check_writable(args.output)
    # --max-states bounds the page; the checks asked for share its time and memory limits.
    with use_limits(replace(limits_of(args), max_states=None)):
        return _execute(args)


def _execute(args: argparse.Namespace) -> int:
    spec = load_file(args.file)
    traces: list[tuple[TraceInput, str]] = []  # each with the subject it is about
    for path in args.trace:
        traces.extend(_read_traces(spec, path))
    failed = False
    outcomes: list[CheckOutcome] = []
    for line in args.check:
        outcomes.extend(run_check(spec, c) for c in _checks_at(spec, line))
    if args.all_failures:
        for o in run_checks(spec):
            if isinstance(o, NotImplementedCheck):
                print(f"fsmcheck: note: {o.diagnostics[0].message}", file=sys.stderr)
            elif o.status == "fails":
                outcomes.append(o)
    for o in outcomes:
        failed = failed or o.status == "fails"
        trace = o.result.counterexample
        if trace is None:
            print(f"fsmcheck: note: {o.check.path}:{o.check.line}: check {o.check.text} "
                  f"{o.status}, with no trace to embed", file=sys.stderr)
            continue
        traces.append((_from_check(o.check, trace.to_json(), o.message,
                                   "counterexample" if o.status == "fails" else "witness"),
                       o.check.subject))
    owners = [owner for _t, owner in traces if owner]
    name = args.machine or (owners[0] if owners else subject_name(spec, None, "explore"))
    subject = subject_of(spec, name)
    output = None if args.output == "-" else args.output or f"{_file_name(subject.name)}.html"
    if args.output is None:
        check_writable(output)
    kept = []
    for t, owner in traces:
        if owner and owner != subject.name:
            print(f"fsmcheck: note: {t.name} is about {owner}, not {subject.name}: "
                  "left out", file=sys.stderr)
            continue
        kept.append(t)
    data = build_data(subject, max_states=args.max_states, traces=kept)
    write_output(output, page_of(subject, data, args.file), "html")
    if output is not None and verbosity() >= 0:
        print(f"wrote {output} ({subject.name}, {len(kept)} trace"
              f"{'' if len(kept) == 1 else 's'})", file=sys.stderr)
    bound = data["bound"]
    if not bound["complete"]:
        print(f"fsmcheck: stopped at {data['stopped']}: {bound['explored']:,} states "
              f"explored, {bound['found']:,} found; the page shows the states beyond "
              "without their reactions", file=sys.stderr)
    if failed:
        return exit_codes.FAILS
    return exit_codes.OK if bound["complete"] else exit_codes.INCONCLUSIVE


def _file_name(name: str) -> str:
    """``name`` as a file name: a system's instance names may hold dots, never slashes."""
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in name)


def _checks_at(spec: Spec, line: int) -> list[CheckSpec]:
    found = [c for c in spec.checks if c.line == line]
    if not found:
        lines = sorted({c.line for c in spec.checks})
        raise FsmUsageError(Diagnostic(
            f"--check {line}: there is no check on line {line} of {spec.path}", None,
            f"checks are on lines {', '.join(map(str, lines))}" if lines
            else "the file has no check lines"))
    return found


def _watch_of(check: CheckSpec) -> tuple[tuple[str, E.Expr], ...]:
    """The guard a check is about, to show at every step of its trace."""
    arg = check.arg
    if check.kind in ("never", "always", "reachable") and arg is not None \
            and not isinstance(arg, str):
        return ((E.to_text(arg), arg),)
    return ()


def _from_check(check: CheckSpec, data: dict[str, Any], message: str, what: str) -> TraceInput:
    return TraceInput(f"{what}: {check.path}:{check.line}: check {check.text}", data,
                      message, _watch_of(check))


def _read_traces(spec: Spec, path: str) -> list[tuple[TraceInput, str]]:
    """The traces in a JSON file, each with the subject it belongs to ('' if unknown)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
        data = json.loads(text)
    except RecursionError:
        raise json_too_deep(text, path) from None
    except FileNotFoundError:
        raise FsmUsageError(Diagnostic(f"--trace {path}: no such file")) from None
    except (OSError, UnicodeDecodeError) as err:
        raise FsmUsageError(Diagnostic(f"--trace {path}: cannot read it: {err}")) from None
    except json.JSONDecodeError as err:
        raise FsmUsageError(Diagnostic(f"--trace {path}: not JSON: {err.msg} at line "
                                       f"{err.lineno}")) from None
    if isinstance(data, dict) and isinstance(data.get("steps"), list):
        return [(TraceInput(f"trace: {path}", data), "")]
    if isinstance(data, dict) and isinstance(data.get("traces"), list):
        return [(TraceInput(f"trace {k + 1}: {path}", t), "")
                for k, t in enumerate(data["traces"]) if isinstance(t, dict)]
    if isinstance(data, dict) and isinstance(data.get("results"), list):
        out = []
        for r in data["results"]:
            if not isinstance(r, dict) or not isinstance(r.get("counterexample"), dict):
                continue
            check = next((c for c in spec.checks if c.line == r.get("line")
                          and c.subject == r.get("subject")), None)
            name = f"{r.get('file', path)}:{r.get('line', '?')}: check {r.get('check', '')}"
            watch = _watch_of(check) if check is not None else ()
            out.append((TraceInput(name, r["counterexample"], str(r.get("message", "")),
                                   watch), str(r.get("subject", ""))))
        if not out:
            raise FsmUsageError(Diagnostic(f"--trace {path}: no result in it has a "
                                           "counterexample"))
        return out
    raise FsmUsageError(Diagnostic(
        f"--trace {path}: not a trace (no 'steps') nor a check result (no 'results')", None,
        "give 'fsmcheck run --format json' or 'fsmcheck check --format json' output"))

