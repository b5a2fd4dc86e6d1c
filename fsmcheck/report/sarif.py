"""SARIF 2.1.0: the format GitHub code scanning and most CI dashboards read.

One run, tool ``fsmcheck``; one result per check that fails or is undecided and per
error (passing checks are not results: code scanning would list them as alerts). Rule ids
are stable: ``fsmcheck/<kind>`` (``fsmcheck/deterministic``), ``fsmcheck/not-<kind>`` for
``check not ...`` lines, and ``fsmcheck/syntax-error`` & co. for files that do not load.
The location is the check line. A counterexample is a ``codeFlow`` whose thread flow
visits the source line of each transition taken, step by step; the transitions of a
witness (both enabled, for determinacy) are ``relatedLocations``.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

from .. import __version__
from ..checks import CheckOutcome
from ..errors import Span
from ..model.trace import format_symbol
from . import FileReport
from .evidence import subject_machine, transition_at
from .rules import check_rule, error_rule, rule_description

SCHEMA = "https://json.schemastore.org/sarif-2.1.0.json"
INFO_URI = "https://pypi.org/project/fsmcheck/"


def _location(path: str, line: int, column: int | None = None,
              end_column: int | None = None, message: str | None = None,
              loc_id: int | None = None) -> dict[str, Any]:
    region: dict[str, Any] = {"startLine": max(1, line)}
    if column is not None:
        region["startColumn"] = max(1, column)
        if end_column is not None and end_column > column:
            region["endColumn"] = end_column
    artifact: dict[str, Any] = {"uri": path.replace("\\", "/")}
    if not path.startswith("/"):
        artifact["uriBaseId"] = "%SRCROOT%"
    loc: dict[str, Any] = {"physicalLocation": {"artifactLocation": artifact,
                                                "region": region}}
    if message is not None:
        loc["message"] = {"text": message}
    if loc_id is not None:
        loc["id"] = loc_id
    return loc


def _span_location(span: Span, message: str | None = None) -> dict[str, Any]:
    end = span.end_column if span.end_line == span.line else None
    return _location(span.path, span.line, span.column, end, message)


def _outcome_result(o: CheckOutcome, rep: FileReport) -> dict[str, Any]:
    c = o.check
    machine = subject_machine(rep.spec, c.subject)
    result: dict[str, Any] = {
        "ruleId": check_rule(c),
        "level": "error" if o.status == "fails" else "warning",
        "kind": "fail" if o.status == "fails" else "open",
        "message": {"text": f"{c.subject}: check {c.text}: {o.message}"},
        "locations": [_span_location(c.span)],
    }
    related: list[dict[str, Any]] = []
    order = machine.inputs if machine is not None else None
    for w in o.result.witnesses:
        for line in w.transitions:
            t = transition_at(machine, line)
            path = t.span.path if t is not None and t.span is not None else c.path
            what = f"{t.source} -> {t.target}" if t is not None else f"line {line}"
            related.append(_location(path, line, message=f"{w.describe(order)}: {what}",
                                     loc_id=len(related) + 1))
        if not w.transitions:
            related.append(_location(c.path, c.line, message=w.describe(order),
                                     loc_id=len(related) + 1))
    if related:
        result["relatedLocations"] = related
    trace = o.result.counterexample
    if trace is not None and trace.steps:
        outputs = machine.outputs if machine is not None else None
        flow = []
        for i, step in enumerate(trace.steps):
            t = transition_at(machine, step.line)
            path = t.span.path if t is not None and t.span is not None else c.path
            text = (f"step {i}: in {step.state}, input {format_symbol(step.input, order)} "
                    f"gives {format_symbol(step.output, outputs)}")
            if step.line is None:
                text += " (stuttering)"
            flow.append({"location": _location(path, step.line or c.line, message=text),
                         "executionOrder": i})
        result["codeFlows"] = [{"message": {"text": f"counterexample, final state "
                                                    f"{trace.final}"},
                                "threadFlows": [{"locations": flow}]}]
    return result


def to_sarif(reports: Sequence[FileReport]) -> str:
    """The SARIF 2.1.0 log for ``reports`` as JSON text."""
    results: list[dict[str, Any]] = []
    errors = False
    for rep in reports:
        for item in rep.items:
            if isinstance(item, CheckOutcome):
                if item.status != "holds":
                    results.append(_outcome_result(item, rep))
                continue
            errors = True
            for d in item.diagnostics:  # one result per diagnostic: each has its place
                loc = (_span_location(d.span) if d.span is not None
                       else _location(d.path or rep.path, 1))
                results.append({"ruleId": error_rule(item), "level": "error", "kind": "fail",
                                "message": {"text": d.render()}, "locations": [loc]})
    rule_ids = sorted({r["ruleId"] for r in results})
    index = {rid: i for i, rid in enumerate(rule_ids)}
    for r in results:
        r["ruleIndex"] = index[r["ruleId"]]
    rules = [{"id": rid, "name": rid.removeprefix("fsmcheck/"),
              "shortDescription": {"text": rule_description(rid)},
              "defaultConfiguration": {"level": "error"}} for rid in rule_ids]
    log = {
        "$schema": SCHEMA,
        "version": "2.1.0",
        "runs": [{
            "tool": {"driver": {"name": "fsmcheck", "version": __version__,
                                "informationUri": INFO_URI, "rules": rules}},
            "invocations": [{"executionSuccessful": not errors}],
            "columnKind": "unicodeCodePoints",
            "results": results,
        }],
    }
    return json.dumps(log, indent=2, ensure_ascii=False) + "\n"
