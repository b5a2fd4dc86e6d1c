"""What the command line writes to a terminal: colour, verbosity, one-line progress.

Everything fsmcheck prints goes through :class:`VisibleText`, which writes control
characters as ``\\uXXXX`` escapes (:func:`fsmcheck.errors.visible`): what fsmcheck prints
cannot drive a terminal (an ESC sequence in a file name, a log's signal name). The
escape sequences fsmcheck itself means (colour, the progress line's carriage return) are
written past that filter, by :func:`paint` and :func:`progress`, and only when the stream
is a terminal (or ``--color always``).

- Colour (``--color auto|always|never``): ``auto`` colours a stream only when it is a
  terminal and ``NO_COLOR`` is not set (https://no-color.org); ``always`` colours even
  into a pipe, ``never`` not at all. Verdicts are green (holds), red (FAILS) and yellow
  (unknown); ``error:`` is red, ``hint:`` and ``note:`` cyan.
- Verbosity (``-q``, ``-v``): -1, 0 or 1, read by the commands (:func:`verbosity`).
- Progress: on a terminal, one line rewritten in place (``\\r``) and cleared by the next
  thing written; elsewhere (a CI log), one line per report.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from typing import Any, TextIO

from ..errors import visible

COLOR_CHOICES = ("auto", "always", "never")

_CODES = {"green": "32", "red": "31", "yellow": "33", "cyan": "36", "bold": "1"}
VERDICT_STYLE = {"holds": "green", "FAILS": "red", "fails": "red", "unknown": "yellow"}


@dataclass
class _Settings:
    color: str = "auto"
    verbosity: int = 0
    changes: bool = False
    progress_open: TextIO | None = None  # the raw stream a progress line is shown on


_SETTINGS = _Settings()


def configure(color: str = "auto", verbosity: int = 0, changes: bool = False) -> None:
    """Set the colour choice, verbosity and trace display of this run (the command
    line's options)."""
    _SETTINGS.color = color
    _SETTINGS.verbosity = verbosity
    _SETTINGS.changes = changes
    _SETTINGS.progress_open = None


def verbosity() -> int:
    """-1 with ``-q``, 1 with ``-v``, else 0."""
    return _SETTINGS.verbosity


def changes_only() -> bool:
    """Whether traces show only what changed from one step to the next (``--changes``)."""
    return _SETTINGS.changes


def _raw(stream: Any) -> TextIO:
    """The stream under a :class:`VisibleText`, or the stream itself."""
    return stream.stream if isinstance(stream, VisibleText) else stream


def _is_tty(stream: Any) -> bool:
    try:
        return bool(_raw(stream).isatty())
    except (AttributeError, ValueError):  # a closed or unusual stream
        return False


def colors(stream: Any) -> bool:
    """Whether ``stream`` gets colour: ``--color``, then ``NO_COLOR``, then a terminal."""
    if _SETTINGS.color == "always":
        return True
    if _SETTINGS.color == "never" or os.environ.get("NO_COLOR"):
        return False
    return _is_tty(stream)


def paint(stream: Any, text: str, style: str | None) -> None:
    """Write ``text`` (made visible) to ``stream``, in ``style`` when it takes colour."""
    if style is None or not colors(stream):
        stream.write(text)
        return
    raw = _raw(stream)
    _clear_progress(raw)
    raw.write(f"\x1b[{_CODES[style]}m{visible(text)}\x1b[0m")


def print_parts(stream: Any, *parts: tuple[str, str | None]) -> None:
    """One line made of ``(text, style)`` parts (style None: plain), then a newline."""
    for text, style in parts:
        paint(stream, text, style)
    stream.write("\n")


def print_diagnostic(text: str, stream: Any) -> None:
    """A rendered diagnostic (``FILE:L:C: error: ...``, the line, the caret, a hint) with
    ``error:`` in red and ``hint:`` in cyan when ``stream`` takes colour."""
    for line in text.split("\n"):
        head, sep, rest = line.partition("error: ")
        if sep and (not head or head.endswith(": ")) and "\n" not in head:
            print_parts(stream, (head, None), ("error:", "red"), (" " + rest, None))
        elif line.startswith(("hint: ", "note: ")):
            print_parts(stream, (line[:5], "cyan"), (line[5:], None))
        else:
            stream.write(line + "\n")


def progress(text: str) -> None:
    """A progress report on stderr: rewritten in place on a terminal, else a line."""
    if _SETTINGS.verbosity < 0:
        return
    stderr = sys.stderr
    if not _is_tty(stderr):
        stderr.write(text + "\n")
        stderr.flush()
        return
    raw = _raw(stderr)
    raw.write("\r" + visible(text) + "\x1b[K")
    raw.flush()
    _SETTINGS.progress_open = raw


def _clear_progress(raw: TextIO) -> None:
    """Erase the progress line before anything else is written to the terminal."""
    if _SETTINGS.progress_open is not None:
        shown, _SETTINGS.progress_open = _SETTINGS.progress_open, None
        shown.write("\r\x1b[K")
        shown.flush()


def end_progress() -> None:
    """Erase a progress line still shown (the end of the run)."""
    if _SETTINGS.progress_open is not None:
        _clear_progress(_SETTINGS.progress_open)


class VisibleText:
    """A text stream that writes control characters as ``\\uXXXX`` escapes: what
    fsmcheck prints cannot drive a terminal, and JSON stays valid and exact. A progress
    line still shown is erased first. Everything but ``write`` is the wrapped stream's
    (``buffer`` for binary output)."""

    def __init__(self, stream: TextIO):
        self.stream = stream

    def write(self, text: str) -> int:
        if text:
            _clear_progress(self.stream)
        self.stream.write(visible(text))
        return len(text)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.stream, name)
