"""Simulation: the greatest relation R with "SPEC matches every move of IMPL, step by step".

``(p, s)`` is in R when for every input symbol x and every reaction ``p -x/y-> p'`` of
the implementation, the specification has a reaction ``s -x/y-> s'`` with ``(p', s')``
in R (outputs compared on the specification's signals). The specification simulates the
implementation when every initial state of the implementation is related to some initial
state of the specification. Simulation implies containment; for a deterministic
specification the two coincide.

R is computed by fixpoint refinement with counters: start from every pair reachable by
matching moves, and remove a pair as soon as one of its implementation moves has no
matching move left in R (each removal decrements the counters of the moves that relied
on it, so every obligation is revisited once per removed match, not once per round).
Moves are grouped by cube of input symbols, as in :mod:`.refinement`.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> tl = load_file("specs/traffic_light.fsm").machine("TrafficLight")
>>> lo = load_file("specs/light_order.fsm").machine("LightOrder")
>>> check_simulation(tl, lo).holds
True
>>> r = check_simulation(lo, tl)
>>> r.holds, r.pair, r.counterexample.seed_notation()
(False, ('red', 'red'), '(absent, red, {sigG})')
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from ..engine.core import search
from ..engine.limits import Budget, Limits, as_budget
from ..model.machine import Machine, Symbol
from ..model.trace import Step, Trace, format_symbol
from ..results import CheckResult, Status
from .refinement import (
    CubeTable,
    Move,
    compared_outputs,
    find_type_mismatches,
    in_environment_of,
    invalid_symbol,
)
from .simulate import is_trace, reactions


@dataclass(frozen=True, slots=True)
class SimulationResult:
    """The verdict of "``spec`` simulates ``impl``", with the relation or the evidence.

    On failure, ``counterexample`` is a trace of the implementation whose last reaction
    is the move that the specification, in state ``pair[1]`` (reached along
    ``spec_states``), cannot match by any move into the relation.
    """

    status: Status
    message: str
    relation: frozenset[tuple[str, str]] = frozenset()
    pair: tuple[str, str] | None = None
    counterexample: Trace | None = None
    spec_states: tuple[str, ...] = ()
    type_errors: tuple[str, ...] = ()
    statistics: Mapping[str, Any] | None = None  # what was explored, when a limit stopped it

    @property
    def holds(self) -> bool:
        return self.status == "holds"

    def to_check_result(self) -> CheckResult:
        return CheckResult(self.status, self.message, (), self.counterexample,
                           self.statistics)


@dataclass(slots=True)
class _Obligation:
    """One implementation move from a pair, and the specification's matches for it."""

    pair: int
    pos: int
    move: Move
    matches: list[int]
    alive: int


Pair = tuple[int, int]  # (implementation state, specification state)


class PairSearch:
    """The pairs reachable by matching moves, a provider of the search core
    (:mod:`fsmcheck.engine.core`). Expanding a pair records, for each implementation move
    on each cube of the joint partition, the specification's matching moves (an
    obligation: the pair stays in R only while one of them leads into R); its steps are
    the matched pairs, labelled by the cube and the implementation's move."""

    def __init__(self, it: CubeTable, st: CubeTable, starts: list[Pair]):
        self.it, self.st, self.starts = it, st, starts
        # Per expanded pair (in expansion order): (cube, move, matched pairs).
        self.expanded: list[tuple[Pair, list[tuple[int, Move, list[Pair]]]]] = []

    def initial(self) -> list[Pair]:
        return self.starts

    def successors(self, pair: Pair) -> Iterator[tuple[tuple[int, Move], Pair]]:
        p, s = pair
        it, st = self.it, self.st
        joint = [(ipc.pos | spc.pos, ipc, spc) for ipc in it.pieces(p) if ipc.moves
                 for spc in st.pieces(s) if not (ipc.pos | spc.pos) & (ipc.neg | spc.neg)]
        # Fewest present signals first, so that the evidence reads simply.
        joint.sort(key=lambda j: (j[0].bit_count(), j[0]))
        owed: list[tuple[int, Move, list[Pair]]] = []
        self.expanded.append((pair, owed))
        for pos, ipc, spc in joint:
            for m in ipc.moves:
                matches = list(dict.fromkeys((m.target, sm.target) for sm in spc.moves
                                             if sm.output == m.output))
                owed.append((pos, m, matches))
                for q in matches:
                    yield (pos, m), q


def check_simulation(impl: Machine, spec: Machine, all_pairs: bool = False,
                     limits: Limits | Budget | None = None) -> SimulationResult:
    """Whether ``spec`` simulates ``impl`` (``impl`` is simulated by ``spec``).

    Parameters
    ----------
    all_pairs
        Compute the relation over every pair of states (for ``--show-relation``), not
        only over the pairs reachable from the initial ones by matching moves.
    limits
        When to stop (by default the current limits; ``max_states`` counts pairs): the
        verdict is then ``unknown``, with what was explored.

    Both machines are explored through the engine (:class:`.refinement.CubeTable`):
    machines with variables (and flattened systems) are related on their (state,
    valuation) pairs, shown as ``mode[x=1]``.
    """
    mismatches = find_type_mismatches(impl, spec)
    if mismatches:
        return SimulationResult("fails", f"{spec.name} cannot simulate {impl.name} by type: "
                                + "; ".join(mismatches), type_errors=tuple(mismatches))
    impl = in_environment_of(impl, spec)
    it = CubeTable(impl, spec.inputs, compared_outputs(impl, spec))
    st = CubeTable(spec, spec.inputs)
    starts = ([(p, s) for p in range(it.size) for s in range(st.size)]
              if all_pairs else [(p, s) for p in it.initial for s in st.initial])
    budget = as_budget(limits)
    provider = PairSearch(it, st, starts)
    walk = search(provider, budget)
    if not walk.complete:
        return SimulationResult("unknown", f"{spec.name} simulates {impl.name} on the pairs "
                                f"explored so far; {walk.stopped('pairs')}",
                                statistics=walk.statistics())
    pairs, pair_id = walk.states, walk.index
    obligations = [_Obligation(pair_id[key], pos, m, [pair_id[q] for q in matches], 0)
                   for key, owed in provider.expanded for pos, m, matches in owed]
    removed_at, reason = _greatest_fixpoint(len(pairs), obligations, budget)
    if removed_at is None:
        return SimulationResult("unknown", f"{spec.name} simulates {impl.name}: not "
                                f"decided; stopped at {budget.describe()} while refining "
                                f"{len(pairs):,} pairs", statistics=budget.statistics(
                                    len(pairs)).to_json())
    relation = frozenset((it.name(p), st.name(s)) for k, (p, s) in enumerate(pairs)
                         if removed_at[k] < 0)
    for p0 in it.initial:
        if any(removed_at[pair_id[(p0, s0)]] < 0 for s0 in st.initial):
            continue
        return _failure(impl, spec, it, st, pairs, pair_id, obligations,
                        removed_at, reason, p0, relation)
    return SimulationResult(
        "holds", f"{spec.name} simulates {impl.name} ({len(relation)} related pairs of "
        f"{len(pairs)} explored)", relation)


def _greatest_fixpoint(n: int, obligations: list[_Obligation], budget: Budget
                       ) -> tuple[list[int] | None, list[int]]:
    """Remove the pairs with an obligation no match in R meets, until none is left:
    per pair, the time it left R (-1: it stays) and the obligation that removed it.
    (None, []) when a limit stops the refinement."""
    users: list[list[int]] = [[] for _ in range(n)]  # who relies on each pair being in R
    for o_id, o in enumerate(obligations):
        o.alive = len(o.matches)
        for q in o.matches:
            users[q].append(o_id)
    removed_at = [-1] * n
    reason: list[int] = [-1] * n
    clock = 0
    work: deque[int] = deque()
    for o_id, o in enumerate(obligations):
        if o.alive == 0 and removed_at[o.pair] < 0:
            removed_at[o.pair], reason[o.pair] = clock, o_id
            clock += 1
            work.append(o.pair)
    while work:
        if clock & 1023 == 0 and budget.tick(n) is not None:
            return None, []
        q = work.popleft()
        for o_id in users[q]:
            o = obligations[o_id]
            o.alive -= 1
            if o.alive == 0 and removed_at[o.pair] < 0:
                removed_at[o.pair], reason[o.pair] = clock, o_id
                clock += 1
                work.append(o.pair)
    return removed_at, reason


def _failure(impl: Machine, spec: Machine, it: CubeTable, st: CubeTable,
             pairs: list[tuple[int, int]], pair_id: dict[tuple[int, int], int],
             obligations: list[_Obligation],
             removed_at: list[int], reason: list[int], p0: int,
             relation: frozenset[tuple[str, str]]) -> SimulationResult:
    # From the initial pair, follow the move that broke each pair, into the match that
    # left R first: removal times strictly decrease, so this ends at a pair where the
    # specification has no matching move at all.
    k = pair_id[(p0, st.initial[0])]
    steps: list[Step] = []
    behavior: list[tuple[Symbol, Symbol]] = []
    spec_codes = [pairs[k][1]]
    while True:
        o = obligations[reason[k]]
        x = it.symbol(o.pos)
        state, vals = it.show(pairs[k][0])
        steps.append(Step(state, x & set(impl.inputs), o.move.full_output, vals,
                          o.move.line))
        behavior.append((x, o.move.output))
        if not o.matches:
            break
        k = min(o.matches, key=lambda q: removed_at[q])
        spec_codes.append(pairs[k][1])
    last = obligations[reason[k]]
    final, final_vals = it.show(last.move.target)
    trace = Trace(tuple(steps), final, final_vals)
    spec_path = [st.name(c) for c in spec_codes]
    why = is_trace(impl, trace) or invalid_symbol([x for x, _y in behavior])
    if why is not None:
        raise AssertionError(f"simulation counterexample does not replay on {impl.name}: "
                             f"{why}")
    # The specification follows along the chosen states and then has no matching move.
    for i, (x, y) in enumerate(behavior):
        xs = x & set(spec.inputs)
        mode, vals = st.show(spec_codes[i])
        options = {(r.target, r.valuation) for r in reactions(spec, mode, xs, vals)
                   if r.output == y and r.violation is None}
        ok = (not options) if i == len(behavior) - 1 else st.show(spec_codes[i + 1]) in options
        if not ok:
            raise AssertionError(f"simulation counterexample does not replay on {spec.name} "
                                 f"at step {i}")
    p, s = it.name(pairs[k][0]), st.name(pairs[k][1])
    x, y = behavior[-1]
    i = len(steps) - 1
    reach = "" if i == 0 else (f" (reached after {i} reaction{'s' if i > 1 else ''}, "
                               f"{spec.name} following {' -> '.join(spec_path)})")
    line = f" (line {last.move.line})" if last.move.line else ""
    message = (f"{spec.name} does not simulate {impl.name}: in the pair ({p}, {s}){reach}, "
               f"{impl.name} can react to {format_symbol(x, spec.inputs)} with "
               f"{format_symbol(y, spec.outputs)}{line}, and {spec.name} in {s} has no such "
               "reaction")
    return SimulationResult("fails", message, relation, (p, s), trace, tuple(spec_path))


def check_simulates(spec: Machine, impl: Machine, limits: Limits | Budget | None = None
                    ) -> CheckResult:
    """``check simulates OTHER`` in the block of ``spec``: ``spec`` simulates ``impl``."""
    return check_simulation(impl, spec, limits=limits).to_check_result()


__all__ = ["PairSearch", "SimulationResult", "check_simulates", "check_simulation"]
