"""Traces and behaviors as the seed defines them, and their JSON shape (docs/cli.md).

A trace is a sequence ``(x_i, s_i, y_i)``: the input symbol, the state in which the
reaction happens, and the output symbol. ``final`` is the state after the last reaction.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .machine import ProductState, Symbol
from .signals import symbol_text

Valuation = tuple[tuple[str, int | bool], ...]


def state_json(state: str) -> str | dict[str, str]:
    """A state as JSON: its name, or for a system ``{"Member": "state", ...}``."""
    return dict(state.parts) if isinstance(state, ProductState) else str(state)


def state_from_json(data: object) -> str:
    """The inverse of :func:`state_json`."""
    if isinstance(data, Mapping):
        return ProductState(tuple((str(k), str(v)) for k, v in data.items()))
    return str(data)


def format_symbol(symbol: Symbol, order: Sequence[str] | None = None) -> str:
    """The seed's notation: ``{timeR, isCar}`` or ``absent``.

    Signals are listed in ``order`` (a machine's declaration order) when given, else
    sorted, so the text is the same on every run.

    >>> format_symbol(frozenset({"isCar", "timeR"}), ["timeR", "isCar"])
    '{timeR, isCar}'
    """
    if not symbol:
        return "absent"
    if order is None:
        return "{" + ", ".join(map(symbol_text, sorted(symbol))) + "}"
    rank = {name: i for i, name in enumerate(order)}
    return "{" + ", ".join(map(symbol_text, sorted(
        symbol, key=lambda n: (rank.get(n, len(rank)), n)))) + "}"


@dataclass(frozen=True, slots=True)
class Step:
    """One reaction: in ``state`` (with ``vars``), input ``input`` gave ``output``."""

    state: str
    input: Symbol
    output: Symbol
    vars: Valuation = ()
    line: int | None = None  # source line of the transition taken; None when stuttering

    def to_json(self) -> dict[str, Any]:
        return {
            "state": state_json(self.state),
            "input": sorted(self.input),
            "output": sorted(self.output),
            "vars": dict(self.vars),
        }


@dataclass(frozen=True, slots=True)
class Blocked:
    """Why a run stopped early: no reaction at step ``step`` (or an illegal one)."""

    step: int
    state: str
    input: Symbol
    reason: str

    def to_json(self) -> dict[str, Any]:
        return {"step": self.step, "state": state_json(self.state), "input": sorted(self.input),
                "reason": self.reason}


@dataclass(frozen=True, slots=True)
class Trace:
    """A finite trace, or a lasso when ``loop_start`` is set."""

    steps: tuple[Step, ...]
    final: str
    final_vars: Valuation = ()
    loop_start: int | None = None
    blocked: Blocked | None = None

    @property
    def inputs(self) -> tuple[Symbol, ...]:
        return tuple(s.input for s in self.steps)

    @property
    def outputs(self) -> tuple[Symbol, ...]:
        return tuple(s.output for s in self.steps)

    @property
    def states(self) -> tuple[str, ...]:
        return (*tuple(s.state for s in self.steps), self.final)

    @property
    def behavior(self) -> tuple[tuple[Symbol, ...], tuple[Symbol, ...]]:
        """The pair (input sequence, output sequence)."""
        return self.inputs, self.outputs

    def seed_notation(self, inputs: Sequence[str] | None = None,
                      outputs: Sequence[str] | None = None) -> str:
        """``({timeR}, red, {sigR}), ...`` as in Example 1.10."""
        return ", ".join(
            f"({format_symbol(s.input, inputs)}, {s.state}, {format_symbol(s.output, outputs)})"
            for s in self.steps
        )

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "steps": [s.to_json() for s in self.steps],
            "final": state_json(self.final),
            "loop_start": self.loop_start,
        }
        if self.final_vars:
            out["final_vars"] = dict(self.final_vars)
        if self.blocked is not None:
            out["blocked"] = self.blocked.to_json()
        return out

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Trace:
        """A trace from the ``cli.md`` JSON shape (as printed by ``run`` and ``check``)."""
        steps = tuple(
            Step(state_from_json(s["state"]), frozenset(s.get("input", ())),
                 frozenset(s.get("output", ())),
                 tuple(dict(s.get("vars", {})).items()))
            for s in data["steps"]
        )
        # Variables keep the order of the JSON object, which is the order fsmcheck wrote
        # them in (declaration order); replay compares valuations by name anyway.
        final_vars = tuple(dict(data.get("final_vars", {})).items())
        return cls(steps, state_from_json(data["final"]), final_vars, data.get("loop_start"))


def trace_table(trace: Trace, variables: Sequence[str] = (),
                inputs: Sequence[str] | None = None,
                outputs: Sequence[str] | None = None) -> list[list[str]]:
    """Rows ``step, state, input, output[, variables]`` for printing."""
    rows = []
    for i, s in enumerate(trace.steps):
        row = [str(i), s.state, format_symbol(s.input, inputs), format_symbol(s.output, outputs)]
        if variables:
            vals = dict(s.vars)
            row.append(", ".join(f"{v}={_show(vals[v])}" for v in variables if v in vals))
        rows.append(row)
    return rows


def _show(v: int | bool) -> str:
    return str(v).lower() if isinstance(v, bool) else str(v)
