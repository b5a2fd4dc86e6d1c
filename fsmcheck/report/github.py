"""GitHub Actions workflow commands: ``::error file=F,line=L,col=C,title=T::MESSAGE``.

Printed in a workflow step, each line becomes an annotation on the spec's line in the
pull request. A failing check or an error is ``::error``; an undecided check (a limit was
reached) is ``::warning``; passing checks print nothing. The last line is a summary.

Examples
--------
>>> escape_data("50% done\\nnext")
'50%25 done%0Anext'
>>> escape_property("a,b:c")
'a%2Cb%3Ac'
"""

from __future__ import annotations

from collections.abc import Sequence

from ..checks import CheckOutcome
from . import FileReport
from .evidence import evidence_text
from .rules import check_rule, error_rule


def escape_data(text: str) -> str:
    """The message part of a workflow command (GitHub's escaping rules)."""
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def escape_property(text: str) -> str:
    """A ``key=value`` property of a workflow command."""
    return escape_data(text).replace(":", "%3A").replace(",", "%2C")


def _command(level: str, path: str, line: int | None, col: int | None, title: str,
             message: str) -> str:
    props = [f"file={escape_property(path)}"]
    if line is not None:
        props.append(f"line={line}")
    if col is not None:
        props.append(f"col={col}")
    props.append(f"title={escape_property(title)}")
    return f"::{level} {','.join(props)}::{escape_data(message)}"


def to_github(reports: Sequence[FileReport]) -> str:
    """The workflow-command lines for ``reports`` and a summary line."""
    lines: list[str] = []
    counts = {"holds": 0, "fails": 0, "unknown": 0}
    n_errors = 0
    for rep in reports:
        for item in rep.items:
            if isinstance(item, CheckOutcome):
                counts[item.status] += 1
                if item.status == "holds":
                    continue
                c = item.check
                level = "error" if item.status == "fails" else "warning"
                lines.append(_command(level, c.path, c.line, c.span.column, check_rule(c),
                                      f"{c.subject}: check {c.text}: "
                                      + evidence_text(item, rep.spec)))
                continue
            n_errors += 1
            for d in item.diagnostics:
                span = d.span
                lines.append(_command(
                    "error", span.path if span else (d.path or rep.path),
                    span.line if span else None, span.column if span else None,
                    error_rule(item), d.render()))
    total = sum(counts.values())
    lines.append(f"fsmcheck: {total} checks: {counts['holds']} hold, {counts['fails']} fail, "
                 f"{counts['unknown']} unknown; {n_errors} errors")
    return "\n".join(lines) + "\n"
