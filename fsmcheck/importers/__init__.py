"""Other formats read as machines: KISS2 and Graphviz DOT."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import Source, Span
from ..model.machine import Machine

if TYPE_CHECKING:
    from ..lang.loader import Spec


def format_spec(source: Source, machine: Machine, line: int) -> Spec:
    """The spec a file of another format stands for: its one machine, and the two checks
    the format raises (``check deterministic``, ``check receptive``), located at
    ``line`` (the first row or edge), since such a file states no properties."""
    from ..lang.loader import Spec
    from ..lang.lower import CheckSpec

    span = Span(source, line, 1, line, 1 + len(source.line_text(line).rstrip()))
    checks = tuple(CheckSpec(subject=machine.name, kind=kind, negated=False, arg=None,
                             text=kind, span=span) for kind in ("deterministic", "receptive"))
    return Spec(source.path, source, {machine.name: machine}, (machine.name,), checks)
