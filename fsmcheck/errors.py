"""Errors that reach the user: positions in a source file, a message, a caret.

Every error fsmcheck reports about something the user wrote is an :class:`FsmError`
carrying one or more :class:`Diagnostic` records. A diagnostic renders as::

    specs/bad.fsm:7:12: error: unknown state 'gren'
        red -> gren when timeR
               ^^^^
    hint: did you mean 'green'?
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Source:
    """The text of one input file, kept so that diagnostics can quote it."""

    path: str
    text: str

    def line_text(self, line: int) -> str:
        lines = self.text.splitlines()
        if 1 <= line <= len(lines):
            return lines[line - 1]
        return ""


@dataclass(frozen=True, slots=True)
class Span:
    """A region of a source file: 1-based line and column, end column exclusive."""

    source: Source
    line: int
    column: int
    end_line: int
    end_column: int

    @property
    def path(self) -> str:
        return self.source.path

    def __repr__(self) -> str:
        return f"Span({self.source.path!r}, {self.line}:{self.column})"


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One message about one place: ``FILE:LINE:COL: error: MESSAGE``."""

    message: str
    span: Span | None = None
    hint: str | None = None
    path: str | None = None  # for errors about a whole file (no position)

    def render(self) -> str:
        if self.span is None:
            head = f"{self.path}: error: {self.message}" if self.path else f"error: {self.message}"
            return head + (f"\nhint: {self.hint}" if self.hint else "")
        span = self.span
        out = [f"{span.path}:{span.line}:{span.column}: error: {self.message}"]
        text = span.source.line_text(span.line)
        if text:
            prefix = text[: span.column - 1]
            if span.end_line == span.line and span.end_column > span.column:
                width = span.end_column - span.column
            else:
                width = 1
            width = max(1, min(width, len(text) - len(prefix)))
            shown = "".join(c if c.isprintable() or c == "\t" else "\ufffd" for c in text)
            out.append("    " + shown.expandtabs(4))
            out.append("    " + " " * len(prefix.expandtabs(4)) + "^" * width)
        if self.hint:
            out.append(f"hint: {self.hint}")
        return "\n".join(out)


class FsmError(Exception):
    """The base class of every error fsmcheck reports about its input."""

    def __init__(self, diagnostics: Diagnostic | Sequence[Diagnostic]):
        if isinstance(diagnostics, Diagnostic):
            diagnostics = [diagnostics]
        self.diagnostics: tuple[Diagnostic, ...] = tuple(diagnostics)
        super().__init__("\n".join(d.render() for d in self.diagnostics))

    def render(self) -> str:
        return "\n".join(d.render() for d in self.diagnostics)


class FsmSyntaxError(FsmError):
    """The text does not follow the grammar of the ``.fsm`` language."""


class FsmSemanticError(FsmError):
    """The text parses but means nothing: unknown names, duplicates, ranges."""


class FsmUsageError(FsmError):
    """A command-line argument is wrong (unknown machine, bad input sequence...)."""


class ModelError(FsmError):
    """A model object was constructed with inconsistent parts (API misuse)."""


def did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    """A hint naming the closest candidate to a misspelled ``name``, if one is close."""
    pool = sorted(set(candidates))
    close = difflib.get_close_matches(name, pool, n=1, cutoff=0.6)
    if not close:
        lowered = {c.lower(): c for c in pool}
        if name.lower() in lowered:
            close = [lowered[name.lower()]]
    return f"did you mean '{close[0]}'?" if close else None
