"""Check results in the formats CI systems read: JUnit XML, SARIF 2.1.0, GitHub annotations.

``fsmcheck check --format junit|sarif|github`` hands every file's outcomes (and the errors
that kept a file or a check from being decided) to :func:`write_report`, which returns
the text to print. The formatters only describe; the command decides the exit code.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ..checks import CheckOutcome
from ..errors import FsmError
from ..lang.loader import Spec

REPORT_FORMATS = ("junit", "sarif", "github")

Item = CheckOutcome | FsmError


@dataclass(frozen=True, slots=True)
class FileReport:
    """One file given to ``check``: its spec (None if it did not load) and, in file order,
    each check's outcome or the error that stopped it (a load error comes alone)."""

    path: str
    spec: Spec | None
    items: tuple[Item, ...]


def write_report(fmt: str, reports: Sequence[FileReport]) -> str:
    """The report in format ``fmt`` (one of :data:`REPORT_FORMATS`), ending with a newline."""
    if fmt == "junit":
        from .junit import to_junit

        return to_junit(reports)
    if fmt == "sarif":
        from .sarif import to_sarif

        return to_sarif(reports)
    if fmt == "github":
        from .github import to_github

        return to_github(reports)
    raise ValueError(f"unknown report format {fmt!r}; expected one of {REPORT_FORMATS}")


__all__ = ["REPORT_FORMATS", "FileReport", "Item", "write_report"]
