"""Machines written in other tools' formats: DOT, Mermaid, KISS2, Promela, NuSMV, SCXML.

Each format is one module with one ``to_<format>(machine) -> str`` function;
:func:`export_machine` picks one by name (``fsmcheck export --format NAME``).
"""

from __future__ import annotations

from collections.abc import Callable

from ..errors import Diagnostic, FsmUsageError
from ..model.machine import Machine

FORMATS = ("dot", "mermaid", "kiss2", "promela", "smv", "scxml")


def _writer(fmt: str) -> Callable[[Machine], str]:
    if fmt == "dot":
        # The exchange dialect of the automata-learning tools (Mealy `in / out` edges),
        # which `fsmcheck import dot` reads back; `fsmcheck render` draws diagrams.
        from .dot import to_dot

        return to_dot
    if fmt == "mermaid":
        from .mermaid import to_mermaid

        return to_mermaid
    if fmt == "kiss2":
        from .kiss2 import to_kiss2

        return to_kiss2
    if fmt == "promela":
        from .promela import to_promela

        return to_promela
    if fmt == "smv":
        from .smv import to_smv

        return to_smv
    if fmt == "scxml":
        from .scxml import to_scxml

        return to_scxml
    raise FsmUsageError(Diagnostic(f"unknown export format {fmt!r}", None,
                                   f"the formats are {', '.join(FORMATS)}"))


def export_machine(machine: Machine, fmt: str) -> str:
    """``machine`` as text in format ``fmt`` (one of :data:`FORMATS`)."""
    return _writer(fmt)(machine)


__all__ = ["FORMATS", "export_machine"]
