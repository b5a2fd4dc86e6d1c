"""``fsmcheck check PATH...``: run every ``check`` line of the files."""

from __future__ import annotations

import argparse
import dataclasses
import re
import sys
import time
from pathlib import Path

from ..analyses.statespace import subject_of
from ..checks import CheckOutcome, NotImplementedCheck, run_checks
from ..engine.limits import use_limits
from ..errors import Diagnostic, FsmError, FsmUsageError
from ..importers.reference import is_reference
from ..lang.loader import Spec, import_roots, inside, load_file
from ..report import REPORT_FORMATS, FileReport, Item, write_report
from ..symbolic.choice import ENGINES, use_engine, use_progress
from . import exit_codes, jsonout
from .limits import add_limit_options, limits_of
from .run_cmd import add_changes_option
from .terminal import VERDICT_STYLE, print_diagnostic, print_parts, progress, verbosity
from .workers import add_worker_options, workers_of


def add_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("check", help="run every check in .fsm files (directories: all *.fsm)",
                       description="Run every `check` line of the given files; directories "
                                   "are searched for *.fsm files.")
    p.add_argument("paths", nargs="+", metavar="PATH",
                   help="a .fsm file (FILE:LINE: only the check on that line), or a "
                        "directory (every *.fsm below it)")
    p.add_argument("--format", choices=["text", "json", *REPORT_FORMATS], default="text")
    p.add_argument("-k", metavar="PATTERN", dest="select", default=None,
                   help="run only the checks whose 'Subject: check ...' text contains "
                        "PATTERN (case does not matter; 'not PATTERN' runs the others)")
    add_changes_option(p)
    add_limit_options(p)
    add_worker_options(p)
    p.add_argument("--engine", choices=ENGINES, default="explicit",
                   help="how `never`/`always` are decided: explicit enumeration (default), "
                        "bmc (bounded), induction (k-induction), pdr (IC3 over z3), bdd "
                        "(binary decision diagrams: also reachable, ctl and ltl), or auto "
                        "(explicit when small, else bmc then pdr; the result says which)")
    p.add_argument("--max-nodes", type=int, default=None, metavar="N",
                   help="--engine bdd: stop when the BDDs hold more than N live nodes "
                        "(verdict unknown, exit 3)")
    p.set_defaults(execute=execute)


SPEC_SUFFIXES = (".fsm", ".kiss2", ".dot", ".scxml")  # what the loader reads
_AT_LINE = re.compile(r"(?P<path>.+):(?P<line>[0-9]+)\Z")


def split_lines(paths: list[str]) -> tuple[list[str], dict[str, set[int]]]:
    """``FILE:LINE`` arguments as FILE and the lines asked for (a path that exists as
    written is a path, whatever it ends with)."""
    plain: list[str] = []
    lines: dict[str, set[int]] = {}
    for raw in paths:
        m = _AT_LINE.match(raw)
        if m and not Path(raw).exists() and Path(m.group("path")).is_file():
            plain.append(m.group("path"))
            lines.setdefault(m.group("path"), set()).add(int(m.group("line")))
        else:
            plain.append(raw)
    return plain, lines


def collect_files(paths: list[str]) -> tuple[list[str], list[Diagnostic]]:
    """The .fsm files named or found below the directories named, in a stable order."""
    files: list[str] = []
    problems: list[Diagnostic] = []
    for raw in paths:
        p = Path(raw)
        if p.is_file() and p.suffix.lower() not in SPEC_SUFFIXES:
            problems.append(Diagnostic(
                f"not a spec: fsmcheck checks {', '.join(SPEC_SUFFIXES)} files", None,
                path=raw, hint="name the .fsm files, or a directory to check every "
                               "*.fsm below it"))
            continue
        if p.is_dir():
            found = sorted(str(f) for f in p.rglob("*.fsm") if f.is_file())
            if not found:
                problems.append(Diagnostic("no .fsm files in this directory", None, path=raw))
            for f in found:
                if inside(Path(f).resolve(), import_roots(None)):
                    files.append(f)
                else:  # a symbolic link out of the tree: read no more than an import would
                    problems.append(Diagnostic(
                        "a link to a file outside the directories given; not read", None,
                        path=f, hint="name it on the command line, or --allow-import DIR"))
        elif p.exists() or is_reference(raw):  # a file, or pkg.module:Class
            files.append(raw)
        else:
            problems.append(Diagnostic("no such file or directory", None, path=raw))
    return list(dict.fromkeys(files)), problems


def execute(args: argparse.Namespace) -> int:
    limits = limits_of(args)
    max_nodes = getattr(args, "max_nodes", None)
    if max_nodes is not None:
        if max_nodes < 1:
            raise FsmError(Diagnostic(f"--max-nodes must be at least 1, got {max_nodes}"))
        limits = dataclasses.replace(limits, max_nodes=max_nodes)
    with use_limits(limits), use_engine(getattr(args, "engine", "explicit")), \
            use_progress(_bdd_progress), workers_of(args):
        return _execute(args)


def _bdd_progress(line: str) -> None:
    progress(f"fsmcheck: {line}")


def selected(spec: Spec, lines: set[int] | None, pattern: str | None) -> Spec:
    """``spec`` with only the checks on ``lines`` (None: all) whose ``Subject: check
    TEXT`` contains ``pattern`` (``not P``: does not contain P), case ignored.

    Raises
    ------
    FsmUsageError
        For a line that holds no check.
    """
    checks = spec.checks
    if lines is not None:
        missing = sorted(n for n in lines if all(c.line != n for c in checks))
        if missing:
            shown = sorted({c.line for c in checks})
            raise FsmUsageError(Diagnostic(
                f"no check on line {', '.join(map(str, missing))} of {spec.path}", None,
                f"its checks are on lines {', '.join(map(str, shown))}" if shown
                else "the file has no check lines"))
        checks = tuple(c for c in checks if c.line in lines)
    if pattern is not None:
        words = pattern.split(None, 1)
        negated = len(words) == 2 and words[0] == "not"
        wanted = (words[1] if negated else pattern).lower()
        checks = tuple(c for c in checks
                       if (wanted in f"{c.subject}: check {c.text}".lower()) != negated)
    return dataclasses.replace(spec, checks=checks)


def _execute(args: argparse.Namespace) -> int:
    paths, lines = split_lines(args.paths)
    files, problems = collect_files(paths)
    for d in problems:
        print_diagnostic(d.render(), sys.stderr)
        sys.stderr.flush()
    outcomes: list[CheckOutcome] = []
    had_error = bool(problems)
    items: dict[str, list[Item]] = {d.path or "": [FsmError(d)] for d in problems}
    specs: dict[str, Spec] = {}
    for f in files:
        try:
            spec = load_file(f)
        except FsmError as err:
            sys.stdout.flush()
            print(err.render(), file=sys.stderr, flush=True)
            had_error = True
            items[f] = [err]
            continue
        if not spec.machines and not spec.systems and not spec.hybrids:
            # An empty (or comment-only) spec is a file that lost its content or was
            # never written: saying "0 checks" and exit 0 would hide that in CI.
            sys.stdout.flush()
            print(Diagnostic("the file defines no machine or system", None, path=f,
                             hint="nothing to check: a spec holds 'machine NAME { ... }' "
                                  "blocks").render(), file=sys.stderr, flush=True)
            had_error = True
            items[f] = [FsmError(Diagnostic("the file defines no machine or system", None,
                                            path=f))]
            continue
        try:
            spec = selected(spec, lines.get(f), getattr(args, "select", None))
        except FsmError as err:
            print_diagnostic(err.render(), sys.stderr)
            had_error = True
            items[f] = [err]
            continue
        specs[f] = spec
        items[f] = []
        start = time.perf_counter()
        for item in run_checks(spec):
            took, start = time.perf_counter() - start, time.perf_counter()
            if isinstance(item, NotImplementedCheck):
                sys.stdout.flush()
                print_diagnostic(item.render(), sys.stderr)
                sys.stderr.flush()
                had_error = True
                items[f].append(item)
            else:
                outcomes.append(item)
                items[f].append(item)
                if args.format == "text" and (item.status != "holds" or verbosity() >= 0):
                    print_outcome(item, spec, took)
    summary = {s: sum(o.status == s for o in outcomes) for s in ("holds", "fails", "unknown")}
    if args.format == "json":
        errors = [error_json(item, path) for path, v in items.items() for item in v
                  if isinstance(item, FsmError)]
        jsonout.dump({"results": [o.to_json() for o in outcomes], "summary": summary,
                      "errors": [e for group in errors for e in group]}, sys.stdout)
    elif args.format in REPORT_FORMATS:
        sys.stdout.write(write_report(args.format, [FileReport(p, specs.get(p), tuple(v))
                                                    for p, v in items.items()]))
    elif outcomes or not had_error:
        noun = "check" if len(outcomes) == 1 else "checks"
        print_parts(sys.stdout, (f"{len(outcomes)} {noun}: ", None),
                    (f"{summary['holds']} hold", "green" if summary["holds"] else None),
                    (", ", None),
                    (f"{summary['fails']} fail", "red" if summary["fails"] else None),
                    (", ", None),
                    (f"{summary['unknown']} unknown",
                     "yellow" if summary["unknown"] else None))
    if had_error:
        return exit_codes.ERROR
    if not outcomes:
        # Nothing was checked: a CI step pointed at the wrong files must not go green.
        sys.stdout.flush()
        print(f"fsmcheck: no checks found in {', '.join(files)}: nothing was checked "
              "(a spec's checks are its 'check' lines)", file=sys.stderr, flush=True)
        return exit_codes.NOTHING_CHECKED
    if summary["fails"]:
        return exit_codes.FAILS
    if summary["unknown"]:
        return exit_codes.INCONCLUSIVE
    return exit_codes.OK


def error_json(err: FsmError, path: str) -> list[dict[str, object]]:
    """The ``errors`` entries of ``check --format json`` for an error about ``path``: one
    per diagnostic, ``file``, ``line`` and ``col`` (null for an error about a whole
    file), ``message`` and, when there is one, ``hint``."""
    out: list[dict[str, object]] = []
    for d in err.diagnostics:
        span = d.span
        entry: dict[str, object] = {"file": span.path if span else (d.path or path),
                                    "line": span.line if span else None,
                                    "col": span.column if span else None,
                                    "message": d.message}
        if d.hint:
            entry["hint"] = d.hint
        out.append(entry)
    return out


def print_outcome(o: CheckOutcome, spec: Spec, seconds: float) -> None:
    """:func:`format_outcome` on stdout, the verdict coloured; with ``-v`` the evidence
    of a check that holds too, and the time it took."""
    head, _nl, rest = format_outcome(o, spec, verbosity() > 0).partition("\n")
    before, sep, verdict = head.rpartition(" ... ")
    timing = f" ({seconds:.2f} s)" if verbosity() > 0 else ""
    print_parts(sys.stdout, (before + sep, None), (verdict, VERDICT_STYLE.get(verdict)),
                (timing, None))
    if rest:
        print(rest)
    sys.stdout.flush()


_PROPERTIES = ("never", "always", "ltl", "ctl")


def format_outcome(o: CheckOutcome, spec: Spec, verbose: bool = False) -> str:
    """``file:line: Subject: check ... holds`` and, below, the evidence."""
    c = o.check
    verdict = {"holds": "holds", "fails": "FAILS", "unknown": "unknown"}[o.status]
    lines = [f"{c.path}:{c.line}: {c.subject}: check {c.text} ... {verdict}"]
    # The evidence of a `check not P` that holds, P a property of the subject's own runs:
    # P's counterexample (docs/cli.md: its entry carries P's witness).
    evidence = c.negated and c.kind in _PROPERTIES and o.result.counterexample is not None
    if o.status != "holds" or o.result.witnesses or o.result.details or verbose or evidence:
        lines.append(f"    {o.message}")
    order = subject_of(spec, c.subject).inputs if c.subject in spec.machines else None
    for w in o.result.witnesses:
        lines.append(f"    {w.describe(order)}")
    lines.extend(f"    {d}" for d in o.result.details)
    trace = o.result.counterexample
    if trace is not None and (o.status == "fails" or (evidence and o.status == "holds")):
        from .run_cmd import format_trace

        # the subject as such: flattening a system of many members only for the names
        # of its signals and variables could take longer than the check
        lines.append(format_trace(subject_of(spec, c.subject), trace, indent="    "))
    return "\n".join(lines)
