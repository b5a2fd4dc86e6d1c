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
from dataclasses import dataclass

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

    @property
    def holds(self) -> bool:
        return self.status == "holds"

    def to_check_result(self) -> CheckResult:
        return CheckResult(self.status, self.message, (), self.counterexample)


@dataclass(slots=True)
class _Obligation:
    """One implementation move from a pair, and the specification's matches for it."""

    pair: int
    pos: int
    move: Move
    matches: list[int]
    alive: int


def check_simulation(impl: Machine, spec: Machine, all_pairs: bool = False,
                     max_pairs: int | None = None) -> SimulationResult:
    """Whether ``spec`` simulates ``impl`` (``impl`` is simulated by ``spec``).

    Parameters
    ----------
    all_pairs
        Compute the relation over every pair of states (for ``--show-relation``), not
        only over the pairs reachable from the initial ones by matching moves.
    max_pairs
        Stop after this many pairs: the verdict is ``unknown``.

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
    pair_id: dict[tuple[int, int], int] = {}
    pairs: list[tuple[int, int]] = []
    queue: deque[int] = deque()

    def add(key: tuple[int, int]) -> int:
        k = pair_id.get(key)
        if k is None:
            k = pair_id[key] = len(pairs)
            pairs.append(key)
            queue.append(k)
        return k

    starts = ([(p, s) for p in range(it.size) for s in range(st.size)]
              if all_pairs else [(p, s) for p in it.initial for s in st.initial])
    for key in starts:
        add(key)
    obligations: list[_Obligation] = []
    while queue:
        k = queue.popleft()
        if max_pairs is not None and len(pairs) > max_pairs:
            return SimulationResult("unknown", f"stopped after {max_pairs} pairs before an "
                                    "answer")
        p, s = pairs[k]
        joint = [(ipc.pos | spc.pos, ipc, spc) for ipc in it.pieces(p) if ipc.moves
                 for spc in st.pieces(s) if not (ipc.pos | spc.pos) & (ipc.neg | spc.neg)]
        # Fewest present signals first, so that the evidence reads simply.
        joint.sort(key=lambda j: (j[0].bit_count(), j[0]))
        for pos, ipc, spc in joint:
            for m in ipc.moves:
                matches = [add((m.target, sm.target))
                           for sm in spc.moves if sm.output == m.output]
                obligations.append(_Obligation(k, pos, m, list(dict.fromkeys(matches)), 0))
    # Who relies on each pair being in R.
    users: list[list[int]] = [[] for _ in pairs]
    for o_id, o in enumerate(obligations):
        o.alive = len(o.matches)
        for q in o.matches:
            users[q].append(o_id)
    removed_at = [-1] * len(pairs)
    reason: list[int] = [-1] * len(pairs)
    clock = 0
    work: deque[int] = deque()
    for o_id, o in enumerate(obligations):
        if o.alive == 0 and removed_at[o.pair] < 0:
            removed_at[o.pair], reason[o.pair] = clock, o_id
            clock += 1
            work.append(o.pair)
    while work:
        q = work.popleft()
        for o_id in users[q]:
            o = obligations[o_id]
            o.alive -= 1
            if o.alive == 0 and removed_at[o.pair] < 0:
                removed_at[o.pair], reason[o.pair] = clock, o_id
                clock += 1
                work.append(o.pair)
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


def check_simulates(spec: Machine, impl: Machine) -> CheckResult:
    """``check simulates OTHER`` in the block of ``spec``: ``spec`` simulates ``impl``."""
    return check_simulation(impl, spec).to_check_result()


__all__ = ["SimulationResult", "check_simulates", "check_simulation"]
