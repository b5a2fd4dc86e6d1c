"""Determinacy and receptiveness, decided over the guard formulas with z3.

Deterministic: for each state and input symbol at most one transition is enabled, and
there is one initial state. Receptive: at least one is enabled. Both are decided by
asking z3 for an input symbol that enables two transitions (or none), so a machine with
40 input signals is checked without enumerating 2^40 symbols. Every offending state is
reported, each with a witness that is re-checked by evaluating the guards directly.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from ..engine.limits import Budget, LimitReached, Limits, as_budget
from ..model import expr as E
from ..model.machine import Machine, Transition
from ..model.signals import is_valued, signal_of
from ..results import CheckResult, Witness


def _solver(machine: Machine):  # type: ignore[no-untyped-def]
    """The decision procedure for ``machine``'s guards: a truth table when they read
    a few pure signals and no variable (z3 is not loaded for a small spec), else z3."""
    if TruthTable.applies(machine):
        return TruthTable(machine.inputs)
    from ..compile.z3guards import GuardSolver  # z3 is loaded only when needed

    return GuardSolver(machine.inputs, machine.variables)


class TruthTable:
    """Guards over pure signals decided by trying input symbols, with
    :class:`~fsmcheck.compile.z3guards.GuardSolver`'s interface and its canonical
    witness: the symbols are tried in the order in which that solver decides them
    (signals in declaration order, each absent before present), so the first symbol
    that satisfies the constraints is the one it reports. A query tries at most
    2^:data:`MAX_SIGNALS` symbols: only the signals its constraints read vary.
    """

    MAX_SIGNALS = 10
    _PLAIN = (E.Signal, E.Not, E.And, E.Or, E.Const)

    def __init__(self, signals: Sequence[str]):
        self.signals = tuple(signals)

    @classmethod
    def applies(cls, machine: Machine) -> bool:
        """Whether every guard of ``machine`` (a machine without variables, its inputs
        pure signals) is a Boolean formula over at most :data:`MAX_SIGNALS` signals."""
        if machine.variables or any(is_valued(s) for s in machine.inputs):
            return False
        if machine.stutter and len(machine.inputs) > cls.MAX_SIGNALS:
            return False  # its "some input present" constraint reads them all
        for state in machine.states:
            guards = [t.guard for t in machine.transitions_from(state)]
            if len(frozenset().union(*map(E.signals_of, guards))) > cls.MAX_SIGNALS:
                return False
            if not all(isinstance(n, cls._PLAIN) for g in guards for n in E.walk(g)):
                return False
        return True

    def find(self, *constraints: E.Expr) -> tuple[frozenset[str], tuple[()]] | None:
        """The canonical input symbol satisfying every constraint (no valuation: the
        machine has no variables), or None."""
        read = frozenset().union(*map(E.signals_of, constraints))
        varying = [s for s in self.signals if s in read]
        n = len(varying)
        for k in range(1 << n):  # bit n-1-i: signal i present, so absent sorts first
            present = frozenset(s for i, s in enumerate(varying) if k >> (n - 1 - i) & 1)
            if all(E.holds(c, present) for c in constraints):
                return present, ()
        return None

    def time_limit(self, seconds: float | None) -> None:
        """Nothing to set: a query is at most 2^MAX_SIGNALS evaluations, and the limits
        are checked before each one."""


@contextmanager
def _bounded(budget: Budget, examined: Callable[[], int]) -> Iterator[Callable[[Any], None]]:
    """Limits for a loop of z3 queries over the states: the callable it yields is called
    before each query (it gives the solver the time left and checks the limits, with
    ``examined()`` states looked at); a query that runs out of time ends the loop with
    :class:`LimitReached` too."""
    def before(gs: Any) -> None:
        budget.require(examined())
        gs.time_limit(budget.remaining())

    try:
        yield before
    except TimeoutError:  # z3guards.SolverTimeout (not imported: z3 may not be loaded)
        raise budget.stop("timeout", examined()) from None


def _enabled_lines(machine: Machine, state: str, w: Witness) -> tuple[int, ...]:
    env = dict(w.vars)
    return tuple(t.line for t in machine.transitions_from(state)
                 if E.holds(t.guard, w.input, env))


def _not_absent(machine: Machine) -> list[E.Expr]:
    """For a ``stutter`` machine, absent is handled by stuttering: look at other symbols."""
    return [E.disj(*(E.Signal(s) for s in machine.inputs))] if machine.stutter else []


def find_nondeterminism(machine: Machine, limits: Limits | Budget | None = None
                        ) -> list[Witness]:
    """Every state with two transitions enabled together (one witness per pair), and
    the initial states when there are several.

    Raises
    ------
    LimitReached
        When a limit (``limits``, by default the current ones) ends the search: the
        states it counts are the machine's states examined.
    """
    found: list[Witness] = []
    gs = _solver(machine)
    extra = _not_absent(machine)
    by_source: dict[str, list[Transition]] = {}
    for t in machine.transitions:
        by_source.setdefault(t.source, []).append(t)
    examined = [0]
    with _bounded(as_budget(limits), lambda: examined[0]) as before:
        for state in machine.states:
            _overlaps(machine, state, by_source.get(state, []), gs, extra, before, found)
            examined[0] += 1
    if len(machine.initial) > 1:
        found.append(Witness(None, frozenset(), initial=machine.initial))
    return found


def _overlaps(machine: Machine, state: str, outgoing: list[Transition], gs: Any,
              extra: list[E.Expr], before: Callable[[Any], None],
              found: list[Witness]) -> None:
    """The witnesses of ``state``: one per pair of its transitions enabled together."""
    for a, b in _candidate_pairs(outgoing):
        before(gs)
        hit = gs.find(a.guard, b.guard, *extra)
        if hit is None:
            continue
        w = Witness(state, hit[0], (a.line, b.line), hit[1])
        _confirm_overlap(machine, state, w, a, b)
        found.append(w)


def _literals(g: E.Expr) -> tuple[frozenset[str], frozenset[str]]:
    """The signals a guard's top-level conjunction requires present, and absent."""
    parts = g.args if isinstance(g, E.And) else (g,)
    pos = frozenset(p.name for p in parts if isinstance(p, E.Signal))
    neg = frozenset(p.arg.name for p in parts
                    if isinstance(p, E.Not) and isinstance(p.arg, E.Signal))
    return pos, neg


def _candidate_pairs(outgoing: list[Transition]) -> list[tuple[Transition, Transition]]:
    """The pairs of transitions that z3 must be asked about: pairs whose guards require
    a signal present and absent, or two values of one enumerated signal, cannot be
    enabled together. A state whose every guard names a value of one signal (a Mealy
    machine's ``i == letter``) is bucketed by that value, so it costs no quadratic scan.
    """
    lits = [_literals(t.guard) for t in outgoing]
    values = [{signal_of(n): n for n in pos if is_valued(n)} for pos, _neg in lits]
    common = set.intersection(*(set(v) for v in values)) if values else set()
    if common:
        key = min(common)
        buckets: dict[str, list[int]] = {}
        for k, v in enumerate(values):
            buckets.setdefault(v[key], []).append(k)
        groups_of_pairs = sorted((i, j) for ks in buckets.values()
                                 for n, i in enumerate(ks) for j in ks[n + 1:])
    else:
        groups_of_pairs = [(i, j) for i in range(len(outgoing))
                           for j in range(i + 1, len(outgoing))]
    out = []
    for i, j in groups_of_pairs:
        (pa, na), (pb, nb) = lits[i], lits[j]
        if pa & nb or pb & na:
            continue
        va, vb = values[i], values[j]
        if any(va[g] != vb[g] for g in va.keys() & vb.keys()):
            continue
        out.append((outgoing[i], outgoing[j]))
    return out


def find_unreceptive(machine: Machine, limits: Limits | Budget | None = None
                     ) -> list[Witness]:
    """Every state with an input symbol (and valuation) that enables no transition.

    Raises
    ------
    LimitReached
        As :func:`find_nondeterminism`.
    """
    found: list[Witness] = []
    gs = _solver(machine)
    extra = _not_absent(machine)
    if machine.stutter and not machine.inputs:
        return found  # the only input symbol is absent, and stuttering handles it
    examined = 0
    with _bounded(as_budget(limits), lambda: examined) as before:
        for state in machine.states:
            guards = [t.guard for t in machine.transitions_from(state)]
            before(gs)
            hit = gs.find(E.negate(E.disj(*guards)), *extra)
            examined += 1
            if hit is None:
                continue
            w = Witness(state, hit[0], (), hit[1])
            if _enabled_lines(machine, state, w):
                raise AssertionError(f"receptiveness witness does not replay: {w}")
            found.append(w)
    return found


def _confirm_overlap(machine: Machine, state: str, w: Witness, a: Transition,
                     b: Transition) -> None:
    lines = _enabled_lines(machine, state, w)
    if a.line not in lines or b.line not in lines or (machine.stutter and not w.input):
        raise AssertionError(f"determinacy witness does not replay: {w}")


def check_deterministic(machine: Machine, limits: Limits | Budget | None = None
                        ) -> CheckResult:
    """Whether ``machine`` is deterministic, with every witness if it is not.

    Examples
    --------
    >>> from fsmcheck.lang.loader import load_text
    >>> m = load_text('''machine M {
    ...   input a, b
    ...   initial s
    ...   s -> s when a
    ...   s -> t when b
    ...   t -> t
    ... }''').machine("M")
    >>> r = check_deterministic(m)
    >>> r.status, r.witnesses[0].describe()
    ('fails', 'update(s, {a, b}) enables lines 4 and 5')
    """
    try:
        ws = find_nondeterminism(machine, limits)
    except LimitReached as stop:
        return _stopped(machine, "deterministic", stop)
    scope = _scope(machine)
    if not ws:
        return CheckResult("holds", f"{machine.name} is deterministic{scope}")
    states = sorted({w.state for w in ws if w.state is not None}, key=machine.states.index)
    parts = []
    if states:
        parts.append("overlapping guards in " + ", ".join(states))
    if any(w.state is None for w in ws):
        parts.append(f"{len(machine.initial)} initial states")
    return CheckResult("fails", f"{machine.name} is not deterministic: {'; '.join(parts)}",
                       tuple(ws))


def check_receptive(machine: Machine, limits: Limits | Budget | None = None
                    ) -> CheckResult:
    """Whether ``machine`` is receptive, with a witness for every state that is not."""
    try:
        ws = find_unreceptive(machine, limits)
    except LimitReached as stop:
        return _stopped(machine, "receptive", stop)
    scope = _scope(machine)
    if not ws:
        return CheckResult("holds", f"{machine.name} is receptive{scope}")
    states = ", ".join(w.state or "" for w in ws)
    return CheckResult("fails", f"{machine.name} is not receptive: no transition for some "
                                f"input in {states}", tuple(ws))


def _stopped(machine: Machine, kind: str, stop: LimitReached) -> CheckResult:
    """``unknown``: a limit ended the z3 queries, after ``stop.states`` states."""
    stats = stop.statistics()
    return CheckResult("unknown", f"{machine.name}: {kind} not decided; stopped at "
                                  f"{stop.budget.describe(stop.limit)} after "
                                  f"{stop.states:,} of {len(machine.states):,} states, in "
                                  f"{stats.seconds:.2f} s", statistics=stats.to_json())


def _scope(machine: Machine) -> str:
    if machine.variables:
        return " (decided over every valuation of its variables within their ranges)"
    return ""
