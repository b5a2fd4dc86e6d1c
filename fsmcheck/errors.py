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
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

# How deeply guards, expressions, temporal formulas and JSON inputs may nest (operators,
# parentheses, brackets inside one another). Everything that walks an expression or a
# formula recursively (lowering, printing, simplification, negation normal form, the
# translations to z3 and to automata, CTL's labelling) stays well within Python's
# recursion limit below it; deeper is an error where the limit is crossed.
MAX_NESTING = 100

# Characters that act on a terminal or on the reader of a file instead of showing:
# the C0 and C1 controls and DEL, the line and paragraph separators, and the
# bidirectional embeddings, overrides and isolates (which reorder what is shown).
_CONTROL = re.compile("[\x00-\x1f\x7f-\x9f\u061c\u200e\u200f\u2028-\u202e\u2066-\u2069]")
# What visible() escapes: those but newline and tab, and what XML cannot hold at all
# (lone surrogates, U+FFFE, U+FFFF).
_ESCAPED = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u061c\u200e\u200f\u2028-\u202e"
                      "\u2066-\u2069\ud800-\udfff\ufffe\uffff]")


def first_control(text: str) -> int | None:
    """Where the first control character of ``text`` is (see ``_CONTROL``), or None.
    Names and values must have none: a value is shown as written in every output.

    >>> first_control("SYN(V,V,0)") is None, first_control("red\\x1b[0m")
    (True, 3)
    """
    m = _CONTROL.search(text)
    return m.start() if m else None


def visible(text: str) -> str:
    """``text`` with each control character but newline and tab written ``\\uXXXX``: safe
    to print on a terminal, and valid in XML and JSON (where the escape reads back).

    >>> visible("red\\x1b[31m\\u202e\\n")
    'red\\\\u001b[31m\\\\u202e\\n'
    """
    return _ESCAPED.sub(lambda m: f"\\u{ord(m.group()):04x}", text)


def normalise_newlines(text: str) -> str:
    """``text`` with every line end written ``\\n``: CRLF (Windows) and a lone CR (old Mac
    OS) end a line too. Columns do not move: a CR is the last character of its line.

    >>> normalise_newlines("a\\r\\nb\\rc\\n")
    'a\\nb\\nc\\n'
    """
    return text.replace("\r\n", "\n").replace("\r", "\n") if "\r" in text else text


@dataclass(frozen=True, slots=True)
class Source:
    """The text of one input file, kept so that diagnostics can quote it.

    The text is kept with its line ends normalised (:func:`normalise_newlines`), and
    lines are what ``\\n`` separates, nothing else (not a form feed, not U+2028): the
    lines every reader of a file counts, so that the line under a caret is the line
    the position names.

    >>> Source("x", "a\\r\\nb\\fc\\rd").line_text(3)
    'd'
    """

    path: str
    text: str

    def __post_init__(self) -> None:
        object.__setattr__(self, "text", normalise_newlines(self.text))

    def line_text(self, line: int) -> str:
        lines = self.text.split("\n")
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


# A quoted source line longer than this is shown as the part around the column.
_QUOTED = 120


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
            if span.end_line == span.line and span.end_column > span.column:
                width = span.end_column - span.column
            else:
                width = 1
            start = 0
            if len(text) > _QUOTED:  # a long line: the part around the column
                start = max(0, min(span.column - 1 - _QUOTED // 2, len(text) - _QUOTED))
                text = ("…" if start else "") + text[start: start + _QUOTED] + (
                    "…" if start + _QUOTED < len(text) else "")
                start -= 1 if start else 0
            prefix = text[: span.column - 1 - start]
            width = max(1, min(width, len(text) - len(prefix) - (text[-1:] == "…")))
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


# difflib's ratio costs time quadratic in the lengths: it compares names of at most
# _SHORT characters. Longer names are compared by an edit distance bounded by 2, whose
# time is linear in them, on candidates of _BUDGET characters in all at most (beyond,
# only a slip of case is found).
_SHORT, _BUDGET = 64, 200_000


def did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    """A hint naming the closest candidate to a misspelled ``name``, if one is close.

    The time stays small whatever the names (a 4,000-character name is answered at once):
    see ``_SHORT`` and ``_BUDGET``.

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
    if not close and len(name) <= _SHORT:
        short = [c for c in pool if len(c) <= _SHORT]
        close = difflib.get_close_matches(name, short, n=1, cutoff=0.6)
    if not close:
        # difflib misses short names with one slip (``og`` for ``go``): allow one edit,
        # a swap of neighbours included, for names too short for its ratio; a long name
        # may be two edits from the one meant.
        bound = 2 if len(name) > _SHORT else 1
        budget = _BUDGET
        for c in pool:
            if abs(len(c) - len(name)) > bound:
                continue
            budget -= len(c)
            if budget < 0:
                break
            if _edit_distance(name.lower(), c.lower(), bound) <= bound and (
                    len(name) >= 3 or sorted(name.lower()) == sorted(c.lower())):
                close = [c]
                break
    return f"did you mean '{close[0]}'?" if close else None


def _edit_distance(a: str, b: str, bound: int) -> int:
    """Optimal string alignment distance (insertions, deletions, substitutions and swaps
    of neighbouring characters, each costing 1) when it is at most ``bound``, else
    ``bound + 1``. Only the diagonal band ``|i - j| <= bound`` of the table is kept
    (entry ``k`` of row ``i`` is column ``j = i - bound + k``), and the computation
    stops once a row exceeds the bound: time and memory O(len(a) * bound).

    >>> _edit_distance("green", "gren", 1), _edit_distance("og", "go", 1)
    (1, 1)
    >>> _edit_distance("a" * 4000, "b" * 4000, 2)
    3
    """
    if abs(len(a) - len(b)) > bound:
        return bound + 1
    over, width = bound + 1, 2 * bound + 1
    # row 0: the distance from "" to b[:j] is j
    prev = [j if 0 <= j <= min(len(b), bound) else over for j in range(-bound, bound + 1)]
    prev2 = [over] * width
    for i in range(1, len(a) + 1):
        cur = [over] * width
        for k in range(width):
            j = i - bound + k
            if j < 0 or j > len(b):
                continue
            if j == 0:
                cur[k] = min(i, over)
                continue
            value = prev[k] + (a[i - 1] != b[j - 1])  # substitution (or a match)
            if k + 1 < width:
                value = min(value, prev[k + 1] + 1)  # a[i-1] deleted
            if k > 0:
                value = min(value, cur[k - 1] + 1)  # b[j-1] inserted
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                value = min(value, prev2[k] + 1)  # neighbours swapped
            cur[k] = min(value, over)
        if min(cur) > bound:
            return over
        prev2, prev = prev, cur
    return prev[len(b) - len(a) + bound]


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
    before = normalise_newlines(data[: err.start].decode("utf-8", "replace"))
    line = before.count("\n") + 1
    column = len(before) - (before.rfind("\n") + 1) + 1
    source = Source(shown, data.decode("utf-8", "replace"))
    return Diagnostic(f"not UTF-8 text: byte 0x{data[err.start]:02x} cannot be decoded",
                      Span(source, line, column, line, column + 1),
                      "save the file as UTF-8")


_JSON_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]')


def json_too_deep(text: str, path: str, first_line: int = 1) -> FsmUsageError:
    """The error for JSON ``text`` that the json module cannot read for its nesting (it
    raised RecursionError): where the brackets nest deeper than MAX_NESTING. ``text``
    starts on line ``first_line`` of ``path`` (a line of a JSON-lines file).

    >>> print(json_too_deep('{"a": ' + "[" * 200, "t.json").diagnostics[0].message)
    JSON nested too deeply (limit 100)
    """
    depth, offset = 0, 0
    for m in _JSON_TOKEN.finditer(text):
        if m.group() in "[{":
            depth += 1
            if depth > MAX_NESTING:
                offset = m.start()
                break
        elif m.group() in "]}":
            depth -= 1
    line = text.count("\n", 0, offset)
    column = offset - (text.rfind("\n", 0, offset) + 1) + 1
    source = Source(path, "\n" * (first_line - 1) + text)
    return FsmUsageError(Diagnostic(f"JSON nested too deeply (limit {MAX_NESTING})",
                                    Span(source, first_line + line, column, first_line + line,
                                         column + 1)))
