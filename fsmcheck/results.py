"""What analyses return: a verdict with its evidence, never a print or an exit code."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

from .model.machine import Symbol
from .model.trace import Trace, Valuation, format_symbol, state_json

Status = Literal["holds", "fails", "unknown"]


@dataclass(frozen=True, slots=True)
class Witness:
    """A state and an input symbol that show a determinacy or receptiveness failure.

    ``transitions`` are the source lines of the transitions enabled together
    (determinacy) or empty (receptiveness: none is enabled). For several initial
    states, ``state`` is ``None`` and ``initial`` lists them.
    """

    state: str | None
    input: Symbol
    transitions: tuple[int, ...] = ()
    vars: Valuation = ()
    initial: tuple[str, ...] = ()

    def describe(self, order: Sequence[str] | None = None) -> str:
        """The seed's notation: ``update(red, {timeR, isCar}) enables lines 7 and 9``."""
        if self.state is None:
            return f"several initial states: {', '.join(self.initial)}"
        where = self.state
        if self.vars:
            where += " with " + ", ".join(f"{k}={str(v).lower()}" for k, v in self.vars)
        call = f"update({where}, {format_symbol(self.input, order)})"
        if not self.transitions:
            return f"{call} enables no transition"
        lines = [str(n) for n in self.transitions]
        joined = lines[0] if len(lines) == 1 else ", ".join(lines[:-1]) + " and " + lines[-1]
        return f"{call} enables lines {joined}"

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"state": None if self.state is None else state_json(self.state),
                               "input": sorted(self.input),
                               "transitions": list(self.transitions)}
        if self.vars:
            out["vars"] = dict(self.vars)
        if self.initial:
            out["initial"] = list(self.initial)
        return out


@dataclass(frozen=True, slots=True)
class CheckResult:
    """The verdict on one property of one subject.

    ``holds`` is about the property itself (``deterministic``), not about a ``check
    not`` line; the caller applies the negation. ``statistics`` says what a search had
    explored when a limit stopped it (``limit``, ``states``, ``depth``, ``seconds``,
    ``resident_memory``), for an ``unknown`` verdict. ``details`` are lines of evidence
    shown under the verdict whatever it is (a hybrid automaton's Zeno report, a timed
    trace).
    """

    status: Status
    message: str
    witnesses: tuple[Witness, ...] = ()
    counterexample: Trace | None = None
    statistics: Mapping[str, Any] | None = None
    details: tuple[str, ...] = ()

    @property
    def holds(self) -> bool:
        return self.status == "holds"
