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

from ..model import expr as E
from ..model.machine import Machine, Transition, member_transitions
from ..model.rewrite import specialise
from ..model.signals import Exclusion, groups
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
        self._mate_bits = Exclusion(self.bits).mates  # the same, as bit masks
        self._by_source: dict[str, list[Transition]] | None = None
        self._by_mode: dict[str, tuple[list[Transition], list[frozenset[str]]]] = {}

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

    def transitions(self, mode: str) -> tuple[list[Transition], list[frozenset[str]]]:
        """The transitions of ``mode`` as :func:`~fsmcheck.compose.flatten.member_transitions`
        gives them (stuttering explicit), and the signals each one's assignments read;
        the machine's transitions are grouped by source once, not scanned per mode."""
        found = self._by_mode.get(mode)
        if found is not None:
            return found
        if self._by_source is None:
            self._by_source = {}
            for t in self.machine.transitions:
                self._by_source.setdefault(t.source, []).append(t)
        if self.machine.stutter or mode not in self._by_source:
            ts = member_transitions(self.machine, mode)
        else:  # what member_transitions gives without stuttering: the mode's own, in order
            ts = self._by_source[mode]
        reads = [frozenset().union(*(E.signals_of(a.expr) for a in t.assignments))
                 for t in ts]
        found = self._by_mode[mode] = (ts, reads)
        return found

    def _build(self, code: int) -> tuple[Cube, ...]:
        """The input cubes of one local state, by splitting on one signal at a time until
        every guard is decided: a guard ``timeR && isCar`` gives three cubes, not four,
        and a machine with many inputs gets as many cubes as its guards distinguish."""
        mode, valuation = self.decode(code)
        env = dict(valuation)
        ts, reads = self.transitions(mode)
        if not any(reads):
            # Without variables the guards need no rewriting to be read as literals.
            fast = self._literal_rows(ts, [t.guard for t in ts], env) if not env else None
            if fast is not None:
                return fast
        guards0 = [specialise(t.guard, {}, {}, env) for t in ts]
        if not any(reads) and env:
            fast = self._literal_rows(ts, guards0, env)
            if fast is not None:
                return fast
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

        go(guards0, {})
        return tuple(rows)

    def _literals(self, g: E.Expr) -> tuple[int, int] | None:
        """A guard that is a conjunction of signal literals, as (present, absent) bit
        masks; (-1, -1) for ``false``; None for anything else."""
        if isinstance(g, E.Const):
            return (0, 0) if g.value else (-1, -1)
        if isinstance(g, E.Signal):
            return 1 << self.bits[g.name], 0
        if isinstance(g, E.Not) and isinstance(g.arg, E.Signal):
            return 0, 1 << self.bits[g.arg.name]
        if isinstance(g, E.And):
            p = n = 0
            for a in g.args:
                sub = self._literals(a)
                if sub is None or sub[0] < 0:
                    return None
                p, n = p | sub[0], n | sub[1]
            return None if p & n else (p, n)
        return None

    def _literal_rows(self, ts: list[Transition], guards: list[E.Expr],
                      env: dict[str, int | bool]) -> tuple[Cube, ...] | None:
        """:meth:`_build`'s rows by bit operations, when every guard is a conjunction of
        literals and no assignment reads a signal (most machines): the same splits in
        the same order (the lowest undecided signal, absent first), so the same rows."""
        lits: list[tuple[int, int, int]] = []
        for k, g in enumerate(guards):
            pn = self._literals(g)
            if pn is None:
                return None
            if pn[0] >= 0:
                lits.append((k, pn[0], pn[1]))
        rows: list[Cube] = []
        mates = self._mate_bits
        reacted: dict[int, LocalReaction] = {}

        def reaction(k: int) -> LocalReaction:
            r = reacted.get(k)
            if r is None:
                r = reacted[k] = self._react(ts[k], frozenset(), env)
            return r

        def go(pos: int, neg: int, pending: list[tuple[int, int, int]],
               on: tuple[int, ...]) -> None:
            still: list[tuple[int, int, int]] = []
            now = on
            free = 0
            for k, p, n in pending:
                if p & neg or n & pos:
                    continue  # false on this cube
                rest = (p | n) & ~(pos | neg)
                if rest:
                    still.append((k, p, n))
                    free |= rest
                else:
                    now = (*now, k)
            if not still:
                rows.append((pos | neg, pos, tuple(reaction(k) for k in sorted(now))))
                return
            b = free & -free
            go(pos, neg | b, still, now)
            go(pos | b, neg | mates.get(b, 0), still, now)

        go(0, 0, lits, ())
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
