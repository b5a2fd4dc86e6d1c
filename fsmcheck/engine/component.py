"""One machine as an engine component: packed local states and a successor table.

A local state is ``mode * V + valuation`` where the valuation is packed in mixed radix
(each variable contributes ``high - low + 1`` values, a bool two). For each local state
the table lists, per *input cube* (an assignment to the signals that the guards leaving
the mode read, as a care mask and a value mask over the system's signal bits), the
reactions: target code, output bits and the transition taken. Guards are evaluated once
per (local state, cube), never per reaction of the search.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from ..compose.flatten import member_transitions
from ..compose.rewrite import specialise
from ..model import expr as E
from ..model.machine import Machine, Transition
from ..model.signals import groups
from ..model.trace import Valuation

VIOLATION = -1  # target code of a reaction whose assignments leave a variable's range


@dataclass(frozen=True, slots=True)
class LocalReaction:
    """One reaction of a component: ``target`` is a local code, or ``VIOLATION``."""

    target: int
    outputs: int  # bits of the signals emitted
    transition: Transition
    violation: str | None = None


Cube = tuple[int, int, tuple[LocalReaction, ...]]  # care bits, value bits, reactions


class Component:
    """The engine's view of one machine (a member of a system, or a machine alone).

    Parameters
    ----------
    machine
        The machine (signals already renamed for its place in a system).
    bits
        The bit of each signal in the system's numbering.
    """

    def __init__(self, machine: Machine, bits: Mapping[str, int]):
        self.machine = machine
        self.modes = machine.states
        self._mode_index = {s: i for i, s in enumerate(self.modes)}
        self.variables = machine.variables
        self.radices = tuple(2 if v.is_bool else v.high - v.low + 1 for v in self.variables)
        self.valuations = 1
        for r in self.radices:
            self.valuations *= r
        self.size = len(self.modes) * self.valuations
        self.bits = dict(bits)
        self.output_mask = 0
        for o in machine.outputs:
            self.output_mask |= 1 << bits[o]
        self._table: dict[int, tuple[Cube, ...]] = {}
        # Enumerated signals: making one value present makes its mates absent, so that
        # every cube holds only input symbols with at most one value per signal.
        self._mates: dict[str, tuple[str, ...]] = {}
        for names in groups(bits).values():
            for n in names:
                self._mates[n] = tuple(o for o in names if o != n)

    # -- encoding ------------------------------------------------------------------------

    def encode(self, mode: str, valuation: Valuation = ()) -> int:
        code = 0
        for v, (_name, value), r in zip(self.variables, valuation, self.radices, strict=True):
            code = code * r + (int(value) if v.is_bool else int(value) - v.low)
        return self._mode_index[mode] * self.valuations + code

    def decode(self, code: int) -> tuple[str, Valuation]:
        mode, rest = divmod(code, self.valuations)
        values: list[tuple[str, int | bool]] = []
        for v, r in zip(reversed(self.variables), reversed(self.radices), strict=True):
            rest, x = divmod(rest, r)
            values.append((v.name, bool(x) if v.is_bool else x + v.low))
        return self.modes[mode], tuple(reversed(values))

    def initial_codes(self) -> list[int]:
        vals = tuple((v.name, v.initial) for v in self.variables)
        return [self.encode(s, vals) for s in self.machine.initial]

    # -- the successor table -------------------------------------------------------------

    def cubes(self, code: int) -> tuple[Cube, ...]:
        """The reactions of local state ``code`` per input cube (computed once)."""
        found = self._table.get(code)
        if found is None:
            found = self._table[code] = self._build(code)
        return found

    @property
    def table_size(self) -> int:
        """How many local states have their row built."""
        return len(self._table)

    def _build(self, code: int) -> tuple[Cube, ...]:
        """The input cubes of one local state, by splitting on one signal at a time until
        every guard is decided: a guard ``timeR && isCar`` gives three cubes, not four,
        and a machine with many inputs gets as many cubes as its guards distinguish."""
        mode, valuation = self.decode(code)
        env = dict(valuation)
        ts = member_transitions(self.machine, mode)
        reads = [frozenset().union(*(E.signals_of(a.expr) for a in t.assignments))
                 for t in ts]
        rows: list[Cube] = []
        rank = self.bits.__getitem__

        def go(guards: list[E.Expr], fixed: dict[str, bool]) -> None:
            undecided = [E.signals_of(g) for g in guards if not isinstance(g, E.Const)]
            # Assignments may read signals too (`b := go`): decide those as well.
            undecided += [r - fixed.keys() for r, g in zip(reads, guards, strict=True)
                          if g != E.FALSE]
            pending = frozenset().union(*undecided)
            if not pending:
                present = frozenset(s for s, v in fixed.items() if v)
                care = sum(1 << self.bits[s] for s in fixed)
                value = sum(1 << self.bits[s] for s in present)
                rows.append((care, value, tuple(self._react(t, present, env)
                                                for t, g in zip(ts, guards, strict=True)
                                                if g == E.TRUE)))
                return
            s = min(pending, key=rank)
            go([specialise(g, {s: False}, {}, {}) for g in guards], {**fixed, s: False})
            now = {s: True, **{o: False for o in self._mates.get(s, ())}}
            go([specialise(g, now, {}, {}) for g in guards], {**fixed, **now})

        go([specialise(t.guard, {}, {}, env) for t in ts], {})
        return tuple(rows)

    def _react(self, t: Transition, present: frozenset[str],
               env: dict[str, int | bool]) -> LocalReaction:
        outs = 0
        for o in t.outputs:
            outs |= 1 << self.bits[o]
        new = dict(env)
        violation = None
        for a in t.assignments:  # simultaneous: right-hand sides read the old values
            value = E.value_of(a.expr, present, env)
            var = self.machine.variable(a.name)
            if not var.contains(value) and violation is None:
                violation = (f"{a.name} := {value} leaves the range {var.low}..{var.high} "
                             f"of '{a.name}' (line {t.line})")
            new[a.name] = value
        if violation is not None:
            return LocalReaction(VIOLATION, outs, t, violation)
        vals = tuple((v.name, new[v.name]) for v in self.variables)
        return LocalReaction(self.encode(t.target, vals), outs, t)
