"""Bisimulation: are two machines equivalent, reaction for reaction?

Two states are bisimilar when every reaction of one (input symbol, output symbol, next
state) is matched by a reaction of the other with the same symbols into a bisimilar
state, both ways; two machines are when their initial states are. The coarsest
bisimulation of both machines together comes from :mod:`.partition`; when the initial
states are not bisimilar, the evidence is a behavior one machine has and the other
lacks (:mod:`.refinement`), or else one reaction that the other cannot match into a
bisimilar state.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> tl = load_file("specs/traffic_light.fsm").machine("TrafficLight")
>>> check_bisimulation(tl, tl).holds
True
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..engine.limits import Budget, LimitReached, Limits, as_budget
from ..model.machine import Machine
from ..model.signals import groups, signal_of
from ..model.trace import Step, Trace, format_symbol
from ..results import CheckResult, Status
from .partition import bisimulation_blocks
from .refinement import CubeTable, Move, check_containment, invalid_symbol
from .simulate import is_trace


def _distinguish(tp: CubeTable, p: int, tq: CubeTable, q: int, block_p: Mapping[int, int],
                 block_q: Mapping[int, int]) -> tuple[int, Move] | None:
    """A symbol (cube) and a move of ``p`` that ``q`` cannot match into the same block."""
    joint = [(cp.pos | cq.pos, cp, cq) for cp in tp.pieces(p) for cq in tq.pieces(q)
             if not (cp.pos | cq.pos) & (cp.neg | cq.neg)]
    joint.sort(key=lambda j: (j[0].bit_count(), j[0]))
    for pos, cp, cq in joint:
        theirs = {(m.output, block_q[m.target]) for m in cq.moves}
        for m in cp.moves:
            if (m.output, block_p[m.target]) not in theirs:
                return pos, m
    return None


# -- equivalence ----------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class BisimulationResult:
    """The verdict of "``a`` and ``b`` are bisimilar", with a distinguishing trace.

    ``counterexample`` is a trace of the machine named ``trace_of``: a behavior the other
    lacks when their behaviors differ; otherwise one reaction that the other machine,
    in its initial state, can only match into states that are not bisimilar.
    """

    status: Status
    message: str
    classes: tuple[tuple[str, ...], ...] = ()
    counterexample: Trace | None = None
    trace_of: str | None = None
    statistics: Mapping[str, Any] | None = None  # what was explored, when a limit stopped it

    @property
    def holds(self) -> bool:
        return self.status == "holds"

    def to_check_result(self) -> CheckResult:
        return CheckResult(self.status, self.message, (), self.counterexample,
                           self.statistics)


def _type_mismatches(a: Machine, b: Machine) -> list[str]:
    """The signals on which ``a`` and ``b`` differ. The values of an enumerated output
    may differ (which a machine emits is behaviour, compared reaction by reaction); its
    inputs must be the same, values included."""
    out = []
    def same_port(kind: str, s: str, others: tuple[str, ...]) -> bool:
        return kind == "output" and signal_of(s) in groups(others)

    for kind, xs, ys in (("input", a.inputs, b.inputs), ("output", a.outputs, b.outputs)):
        out += [f"{kind} '{s}' of {a.name} is not an {kind} of {b.name}" for s in xs
                if s not in ys and not same_port(kind, s, ys)]
        out += [f"{kind} '{s}' of {b.name} is not an {kind} of {a.name}" for s in ys
                if s not in xs and not same_port(kind, s, xs)]
    return out


def check_bisimulation(a: Machine, b: Machine, limits: Limits | Budget | None = None
                       ) -> BisimulationResult:
    """Whether ``a`` and ``b`` are bisimilar (every initial state of each is bisimilar to
    an initial state of the other).

    Both machines are explored through the engine (:class:`.refinement.CubeTable`), so
    machines with variables (and systems flattened to machines) are compared on their
    reachable (state, valuation) pairs; a pure machine's classes list every state.
    ``limits`` (by default the current ones) bound the whole: the reachable parts, the
    partition refinement and the search for evidence (the verdict is then ``unknown``).
    """
    mismatches = _type_mismatches(a, b)
    if mismatches:
        return BisimulationResult("fails", f"{a.name} and {b.name} are not bisimilar: "
                                  "their signals differ: " + "; ".join(mismatches))
    budget = as_budget(limits)
    try:
        return _decide(a, b, budget)
    except LimitReached as stop:
        stats = stop.statistics()
        return BisimulationResult(
            "unknown", f"{a.name} and {b.name}: bisimilarity not decided; stopped at "
            f"{stop.budget.describe(stop.limit)} after {stop.states:,} states, in "
            f"{stats.seconds:.2f} s", statistics=stats.to_json())


def _decide(a: Machine, b: Machine, budget: Budget) -> BisimulationResult:
    signals = a.inputs
    ta, tb = CubeTable(a, signals), CubeTable(b, signals)
    codes = [list(range(t.size)) if not m.variables else t.reachable(budget)
             for m, t in ((a, ta), (b, tb))]
    members = [(ti, s) for ti, cs in enumerate(codes) for s in cs]
    block = bisimulation_blocks([ta, tb], members, budget)
    block_a = {s: block[i] for i, (ti, s) in enumerate(members) if ti == 0}
    block_b = {s: block[i] for i, (ti, s) in enumerate(members) if ti == 1}
    classes: dict[int, list[str]] = {}
    for x, (ti, s) in enumerate(members):
        name = f"{a.name}.{ta.name(s)}" if ti == 0 else f"{b.name}.{tb.name(s)}"
        classes.setdefault(block[x], []).append(name)
    shown = tuple(tuple(c) for c in classes.values())
    init_a = [block_a[s] for s in ta.initial]
    init_b = [block_b[s] for s in tb.initial]
    if all(x in init_b for x in init_a) and all(y in init_a for y in init_b):
        return BisimulationResult("holds", f"{a.name} and {b.name} are bisimilar "
                                  f"({len(shown)} classes of states)", shown)
    # Evidence: a behavior one has and the other lacks, if there is one (shortest).
    # The verdict is decided: when a limit cuts that search short, the one-step evidence
    # below shows it all the same.
    undecided: str | None = None
    for one, other in ((a, b), (b, a)):
        r = check_containment(one, other, budget)
        if r.status == "unknown":
            undecided = r.message.split("; ", 1)[1]
            break
        if r.status == "fails":
            assert r.counterexample is not None
            return BisimulationResult(
                "fails", f"{a.name} and {b.name} are not bisimilar: {r.message}", shown,
                r.counterexample, one.name)
    # Same behaviors, different branching: an initial state of one with no bisimilar
    # initial state in the other has a reaction that the other's initial state cannot
    # match into a bisimilar state, or the other way round (the partition is a
    # fixpoint, so one step shows it).
    sides = ((a, ta, block_a, b, tb, block_b), (b, tb, block_b, a, ta, block_a))
    for m1, t1, b1, m2, t2, b2 in sides:
        for s1 in t1.initial:
            if b1[s1] in {b2[s] for s in t2.initial}:
                continue
            s2 = t2.initial[0]
            for mm, tm, bm, sm, mo, to, bo, so in ((m1, t1, b1, s1, m2, t2, b2, s2),
                                                    (m2, t2, b2, s2, m1, t1, b1, s1)):
                found = _distinguish(tm, sm, to, so, bm, bo)
                if found is not None:
                    return _evidence(a, b, mm, tm, sm, mo, to, so, found[0], found[1],
                                     shown, undecided)
    raise AssertionError("non-bisimilar initial states without a distinguishing move")


def _evidence(a: Machine, b: Machine, mm: Machine, tm: CubeTable, sm: int, mo: Machine,
              to: CubeTable, so: int, pos: int, move: Move,
              shown: tuple[tuple[str, ...], ...], undecided: str | None
              ) -> BisimulationResult:
    """One reaction that shows the initial states apart; ``undecided`` says why the
    search for a differing behavior did not finish (None: the behaviors are the same)."""
    x = tm.symbol(pos)
    state, vals = tm.show(sm)
    final, final_vals = tm.show(move.target)
    trace = Trace((Step(state, x & set(mm.inputs), move.full_output, vals, move.line),),
                  final, final_vals)
    why = is_trace(mm, trace) or invalid_symbol([x])
    if why is not None:
        raise AssertionError(f"bisimulation evidence does not replay: {why}")
    same = "have the same behaviors but are not bisimilar" if undecided is None else \
        f"are not bisimilar (whether their behaviors differ is not known: {undecided})"
    msg = (f"{a.name} and {b.name} {same}: "
           f"{mm.name} in {tm.name(sm)} can react to {format_symbol(x, mm.inputs)} with "
           f"{format_symbol(move.output, mm.outputs)} into {tm.name(move.target)}, and "
           f"{mo.name} in {to.name(so)} has no matching reaction into a state "
           "bisimilar to that one")
    return BisimulationResult("fails", msg, shown, trace, mm.name)


def check_equivalent(a: Machine, b: Machine, limits: Limits | Budget | None = None
                     ) -> CheckResult:
    """``check equivalent OTHER`` in the block of ``a``."""
    return check_bisimulation(a, b, limits).to_check_result()


__all__ = ["BisimulationResult", "check_bisimulation", "check_equivalent"]
