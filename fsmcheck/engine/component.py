"""One machine as an engine component: packed local states and a successor table.

This module is fsmcheck's one reaction semantics: which transitions a state enables on
an input symbol (guards over signals and variables, ``else`` as the complement of the
other guards, the stuttering convention), what the enabled ones emit and assign, and
when an assignment leaves a variable's range. The engine reads it a cube at a time
(:meth:`Component.cubes`); the simulator asks it about one symbol (:func:`reactions`:
the same transitions of the mode, each guard evaluated on the symbol, the same
updates), so no analysis can disagree with another on what a reaction is.

A local state is ``mode * V + valuation`` where the valuation is packed in mixed radix
(each variable contributes ``high - low + 1`` values, a bool two). For each local state
the table lists, per *input cube* (an assignment to the signals that the guards leaving
the mode read, as a care mask and a value mask over the system's signal bits), the
reactions: target code, output bits and the transition taken. Guards are evaluated once
per (local state, cube), never per reaction of the search.

Examples
--------
>>> from fsmcheck.lang.loader import load_text
>>> m = load_text('''machine T {
...   input go
...   output on
...   initial idle
...   idle -> busy when go / on
...   idle -> idle else
...   busy -> idle
... }''').machine("T")
>>> [(r.target, sorted(r.output)) for r in reactions(m, "idle", frozenset({"go"}))]
[('busy', ['on'])]
>>> c = Component(m, {"go": 0, "on": 1})
>>> [(care, value, [r.target for r in rs]) for care, value, rs in c.cubes(c.encode("idle"))]
[(1, 0, [0]), (1, 1, [1])]
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass

from ..model import expr as E
from ..model.machine import Machine, Symbol, Transition, member_transitions
from ..model.rewrite import specialise
from ..model.signals import Exclusion, groups
from ..model.trace import Valuation

VIOLATION = -1  # target code of a reaction whose assignments leave a variable's range


@dataclass(frozen=True, slots=True)
class LocalReaction:
    """One reaction of a component: ``target`` is a local code, or ``VIOLATION``.

    ``transition`` is the machine's transition as written (a ``stutter`` machine's
    own transitions too, though they are enabled only when some input is present), or
    the self-loop that makes its stuttering explicit (``stutter`` set: line 0, no
    outputs, no assignments).
    """

    target: int
    outputs: int  # bits of the signals emitted
    transition: Transition
    violation: str | None = None
    stutter: bool = False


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
        self._variable = {v.name: v for v in self.variables}
        self.radices = tuple(2 if v.is_bool else v.high - v.low + 1 for v in self.variables)
        self.valuations = 1
        for r in self.radices:
            self.valuations *= r
        self.size = len(self.modes) * self.valuations
        self.bits = dict(bits)
        self._input_bits = {s: bits[s] for s in machine.inputs}
        self.input_names = frozenset(machine.inputs)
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
        self._by_mode: dict[str, tuple[list[Transition], list[frozenset[str]],
                                       list[Transition | None]]] = {}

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

    def env_of(self, mode: str, valuation: Valuation) -> dict[str, int | bool] | None:
        """The values of ``valuation`` (pairs in any order) by name, or None when
        ``mode`` with ``valuation`` is not a state of the machine: an unknown mode, a
        variable missing or unknown, or a value outside its variable's range (or of the
        wrong type)."""
        if mode not in self._mode_index:
            return None
        env = dict(valuation)
        if len(env) != len(self.variables):
            return None
        for v in self.variables:
            x = env.get(v.name)
            if x is None or isinstance(x, bool) != v.is_bool or not v.contains(x):
                return None
        return env

    # -- the successor table -------------------------------------------------------------

    def cubes(self, code: int) -> tuple[Cube, ...]:
        """The reactions of local state ``code`` per input cube (computed once)."""
        found = self._table.get(code)
        if found is None:
            found = self._table[code] = self._build(code)
        return found

    def react(self, code: int, present: int) -> tuple[LocalReaction, ...]:
        """The reactions of local state ``code`` to the one input symbol whose present
        signals are the bits ``present``: what the row of :meth:`cubes` holds on the
        cube that contains the symbol, decided for that symbol alone (no row built; see
        :meth:`react_in`)."""
        mode, valuation = self.decode(code)
        names = frozenset(s for s, b in self._input_bits.items() if present >> b & 1)
        return self.react_in(mode, dict(valuation), names)

    def react_in(self, mode: str, env: dict[str, int | bool],
                 present: frozenset[str]) -> tuple[LocalReaction, ...]:
        """:meth:`react` for a state given as its mode and the values of its variables
        (a state of the machine: see :meth:`env_of`), on the input symbol ``present``."""
        return tuple(self._react(t, o, present, env)
                     for t, o in self.enabled(mode, env, present))

    def enabled(self, mode: str, env: Mapping[str, int | bool],
                present: frozenset[str]) -> list[tuple[Transition, Transition | None]]:
        """The transitions of ``mode`` that the input symbol ``present`` enables with
        the variables at ``env``: the same transitions as the rows of :meth:`cubes`
        (stuttering explicit, ``else`` resolved), each guard evaluated on the symbol;
        each with the machine's transition it stands for (None: stuttering)."""
        ts, _reads, origins = self._mode(mode)
        return [(t, o) for t, o in zip(ts, origins, strict=True)
                if E.holds(t.guard, present, env)]

    @property
    def table_size(self) -> int:
        """How many local states have their row built."""
        return len(self._table)

    def transitions(self, mode: str) -> tuple[list[Transition], list[frozenset[str]]]:
        """The transitions of ``mode`` as :func:`~fsmcheck.model.machine.member_transitions`
        gives them (stuttering explicit), and the signals each one's assignments read;
        the machine's transitions are grouped by source once, not scanned per mode."""
        ts, reads, _origins = self._mode(mode)
        return ts, reads

    def _mode(self, mode: str) -> tuple[list[Transition], list[frozenset[str]],
                                        list[Transition | None]]:
        """:meth:`transitions`, and for each the machine's own transition it stands for
        (None for the stuttering self-loop)."""
        found = self._by_mode.get(mode)
        if found is not None:
            return found
        if self._by_source is None:
            self._by_source = {}
            for t in self.machine.transitions:
                self._by_source.setdefault(t.source, []).append(t)
        own = self._by_source.get(mode, [])
        origins: list[Transition | None]
        if self.machine.stutter:
            # member_transitions: the self-loop on "no input present", then the mode's
            # own transitions in order, each restricted to "some input present".
            ts = self._plain_stutter(member_transitions(self.machine, mode))
            origins = [None, *own]
        else:  # what member_transitions gives without stuttering: the mode's own, in order
            ts = own
            origins = list(own)
        assert len(ts) == len(origins)
        reads = [frozenset().union(*(E.signals_of(a.expr) for a in t.assignments))
                 for t in ts]
        found = self._by_mode[mode] = (ts, reads, origins)
        return found

    def _plain_stutter(self, ts: list[Transition]) -> list[Transition]:
        """``member_transitions``' stuttering in literals where it can be: the self-loop's
        "no input present" as ``!a && !b && ...``, and "some input present" dropped from a
        guard that already requires a signal present (``a && (a || b || ...)`` is ``a``).
        The same input symbols, and guards :meth:`_literal_rows` reads by bit operations:
        a Mealy machine of 120 letters no longer splits on every letter in every state."""
        inputs = self.machine.inputs
        some = E.disj(*(E.Signal(s) for s in inputs))
        loop = ts[0]
        plain = [Transition(loop.source, loop.target,
                            E.conj(*(E.Not(E.Signal(s)) for s in inputs)), loop.outputs,
                            loop.is_else, loop.assignments, loop.line, loop.span)]
        for t in ts[1:]:
            g = t.guard
            if isinstance(g, E.And) and g.args[-1] == some:
                own = E.conj(*g.args[:-1])
                if any(isinstance(a, E.Signal) and a.name in inputs
                       for a in (own.args if isinstance(own, E.And) else (own,))):
                    t = Transition(t.source, t.target, own, t.outputs, t.is_else,
                                   t.assignments, t.line, t.span)
            plain.append(t)
        return plain

    def _build(self, code: int) -> tuple[Cube, ...]:
        """The input cubes of one local state, by splitting on one signal at a time until
        every guard is decided: a guard ``timeR && isCar`` gives three cubes, not four,
        and a machine with many inputs gets as many cubes as its guards distinguish."""
        mode, valuation = self.decode(code)
        env = dict(valuation)
        ts, reads, origins = self._mode(mode)
        if not any(reads):
            # Without variables the guards need no rewriting to be read as literals.
            fast = (self._literal_rows(ts, origins, [t.guard for t in ts], env)
                    if not env else None)
            if fast is not None:
                return fast
        guards0 = [specialise(t.guard, {}, {}, env) for t in ts]
        if not any(reads) and env:
            fast = self._literal_rows(ts, origins, guards0, env)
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
                rows.append((care, value, tuple(
                    self._react(t, o, present, env)
                    for t, o, g in zip(ts, origins, guards, strict=True) if g == E.TRUE)))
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

    def _literal_rows(self, ts: list[Transition], origins: list[Transition | None],
                      guards: list[E.Expr],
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
                r = reacted[k] = self._react(ts[k], origins[k], frozenset(), env)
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

    def _react(self, t: Transition, origin: Transition | None, present: frozenset[str],
               env: dict[str, int | bool]) -> LocalReaction:
        """Transition ``t`` taken with ``present`` signals and ``env`` values: the local
        reaction (:meth:`update` encoded). ``origin`` is the machine's transition that
        ``t`` stands for (None: stuttering)."""
        shown = t if origin is None else origin
        stutter = origin is None
        outs = 0
        for o in t.outputs:
            outs |= 1 << self.bits[o]
        new, violation = self.update(t, present, env)
        if violation is not None:
            return LocalReaction(VIOLATION, outs, shown, violation, stutter)
        return LocalReaction(self._mode_index[t.target] * self.valuations
                             + self._valuation_code(new), outs, shown, None, stutter)

    def update(self, t: Transition, present: frozenset[str],
               env: Mapping[str, int | bool]) -> tuple[Mapping[str, int | bool], str | None]:
        """The values of the variables after ``t`` (``env`` itself when it assigns
        nothing), and why the reaction is illegal: its assignments are simultaneous
        (every right-hand side reads the old values, and the signals ``present``), and
        the first one that leaves its variable's range makes it a violation."""
        if not t.assignments:
            return env, None
        new = dict(env)
        violation = None
        for a in t.assignments:
            value = E.value_of(a.expr, present, env)
            var = self._variable[a.name]
            if not var.contains(value) and violation is None:
                violation = (f"{a.name} := {value} leaves the range {var.low}..{var.high} "
                             f"of '{a.name}' (line {t.line})")
            new[a.name] = value
        return new, violation

    def _valuation_code(self, env: Mapping[str, int | bool]) -> int:
        """The mixed-radix code of the values of ``env`` (:meth:`encode` without the
        mode)."""
        code = 0
        for v, r in zip(self.variables, self.radices, strict=True):
            code = code * r + (int(env[v.name]) if v.is_bool else int(env[v.name]) - v.low)
        return code


# -- one input symbol: the simulator's question ----------------------------------------


@dataclass(frozen=True, slots=True)
class Reaction:
    """One possible update: the next state and output, and what produced it.

    ``transition`` is ``None`` for the stuttering reaction of a ``stutter`` machine.
    ``violation`` is set when the transition's ``do`` part leaves a variable's range:
    the reaction is then illegal (it has no next state: ``target`` is the transition's
    target and ``valuation`` the one it started from) and a run stops there.
    """

    target: str
    output: Symbol
    valuation: Valuation
    transition: Transition | None
    violation: str | None = None


def signal_bits(machine: Machine) -> dict[str, int]:
    """The bit of each signal of a machine alone: its inputs, then its outputs (the
    numbering :class:`~fsmcheck.engine.model.StateSpace` gives a machine)."""
    return {s: i for i, s in enumerate(dict.fromkeys([*machine.inputs, *machine.outputs]))}


class _Alone:
    """A machine alone as the simulator asks about it: its component, and the answers
    it gave (emptied when it reaches :data:`MEMO_SIZE` entries, so that the memory
    stays bounded)."""

    __slots__ = ("answers", "comp")

    def __init__(self, machine: Machine):
        self.comp = Component(machine, signal_bits(machine))
        self.answers: dict[tuple[str, Valuation, Symbol], tuple[Reaction, ...]] = {}


MEMO_SIZE = 1 << 12
_ALONE: OrderedDict[int, tuple[Machine, _Alone]] = OrderedDict()
ALONE_CACHE = 32  # machines whose components and answers are kept


def _alone(machine: Machine) -> _Alone:
    key = id(machine)
    hit = _ALONE.get(key)
    if hit is not None and hit[0] is machine:  # the entry holds the machine: ids are live
        _ALONE.move_to_end(key)
        return hit[1]
    entry = _Alone(machine)
    _ALONE[key] = (machine, entry)
    if len(_ALONE) > ALONE_CACHE:
        _ALONE.popitem(last=False)
    return entry


def reactions(machine: Machine, state: str, symbol: Symbol,
              valuation: Valuation = ()) -> tuple[Reaction, ...]:
    """Every possible update of ``state`` with ``valuation`` on input ``symbol``, in the
    order of the transitions: what the machine's component enables
    (:meth:`Component.enabled`) and updates (:meth:`Component.update`), the reactions
    its successor table holds on the cube that contains ``symbol``.

    Signals of ``symbol`` that are not inputs of ``machine`` do not matter. A
    configuration that is not a state of the machine (an unknown mode, a valuation that
    does not give each variable a value in its range) has no reaction. A set with two
    values of one enumerated signal is not an input symbol (no cube holds it): its
    guards are read as written, as for any set of signal names.
    """
    entry = _alone(machine)
    key = (state, valuation, symbol)
    known = entry.answers.get(key)
    if known is not None:
        return known
    comp = entry.comp
    env = comp.env_of(state, valuation)
    if env is None:
        return ()
    names = symbol & comp.input_names if len(symbol) else symbol
    out: list[Reaction] = []
    variables = machine.variables
    for t, origin in comp.enabled(state, env, names):
        new, violation = comp.update(t, names, env)
        after = env if violation is not None else new  # an illegal reaction has no next state
        out.append(Reaction(t.target, t.outputs, tuple((v.name, after[v.name]) for v in variables),
                            origin, violation))
    answer = tuple(out)
    if len(entry.answers) >= MEMO_SIZE:
        entry.answers.clear()
    entry.answers[key] = answer
    return answer
