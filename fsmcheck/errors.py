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
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path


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
    """A hint naming the closest candidate to a misspelled ``name``, if one is close.

    >>> did_you_mean("gren", ["red", "green", "yellow"])
    "did you mean 'green'?"
    >>> did_you_mean("og", ["go", "stop"])  # two letters swapped
    "did you mean 'go'?"
    >>> did_you_mean("xyz", ["go", "stop"]) is None
    True
    """
    pool = sorted(set(candidates))
    lowered = {c.lower(): c for c in pool}
    close = [lowered[name.lower()]] if name.lower() in lowered and name not in pool else []
    if not close:
        close = difflib.get_close_matches(name, pool, n=1, cutoff=0.6)
    if not close:
        # difflib misses short names with one slip (``og`` for ``go``): allow one edit,
        # a swap of neighbours included, for names too short for its ratio.
        near = [c for c in pool if _edit_distance(name.lower(), c.lower()) <= 1
                and (len(name) >= 3 or sorted(name.lower()) == sorted(c.lower()))]
        close = near[:1]
    return f"did you mean '{close[0]}'?" if close else None


def _edit_distance(a: str, b: str) -> int:
    """Optimal string alignment distance: insertions, deletions, substitutions and
    swaps of neighbouring characters, each costing 1."""
    if abs(len(a) - len(b)) > 1:
        return 2  # more than one edit apart; the exact figure does not matter here
    prev2: list[int] = []
    prev = list(range(len(b) + 1))
    for i in range(1, len(a) + 1):
        cur = [i] + [0] * len(b)
        for j in range(1, len(b) + 1):
            cost = 0 if a[i - 1] == b[j - 1] else 1
            cur[j] = min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost)
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                cur[j] = min(cur[j], prev2[j - 2] + 1)
        prev2, prev = prev, cur
    return prev[len(b)]


MAX_FILE_BYTES = 16 * 1024 * 1024


def read_source(path: str | os.PathLike[str]) -> Source:
    """The text of a spec file, or an :class:`FsmError` saying why it cannot be read."""
    p = Path(path)
    shown = str(path)
    if p.is_dir():
        raise FsmUsageError(Diagnostic("is a directory, not a file", None, path=shown,
                                       hint="'fsmcheck check' takes directories"))
    try:
        size = p.stat().st_size
        if size > MAX_FILE_BYTES:
            raise FsmUsageError(Diagnostic(f"file is too large ({size} bytes)", None,
                                           path=shown))
        data = p.read_bytes()
    except FileNotFoundError:
        raise FsmUsageError(Diagnostic("no such file", None, path=shown)) from None
    except PermissionError:
        raise FsmUsageError(Diagnostic("permission denied", None, path=shown)) from None
    except OSError as err:
        raise FsmUsageError(Diagnostic(f"cannot read: {err.strerror}", None,
                                       path=shown)) from None
    if b"\x00" in data:
        raise FsmUsageError(Diagnostic("not a text file (it contains NUL bytes)", None,
                                       path=shown))
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise FsmUsageError(_not_utf8(shown, data, err)) from None
    return Source(shown, text)


def _not_utf8(shown: str, data: bytes, err: UnicodeDecodeError) -> Diagnostic:
    """Point at the first byte that is not UTF-8, in the line shown with U+FFFD for it."""
    line = data[: err.start].count(b"\n") + 1
    line_start = data.rfind(b"\n", 0, err.start) + 1
    column = len(data[line_start: err.start].decode("utf-8", "replace")) + 1
    source = Source(shown, data.decode("utf-8", "replace"))
    return Diagnostic(f"not UTF-8 text: byte 0x{data[err.start]:02x} cannot be decoded",
                      Span(source, line, column, line, column + 1),
                      "save the file as UTF-8")
