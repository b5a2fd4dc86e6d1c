"""Random compositions of small random machines against a brute-force reference.

The reference composes the members directly with the simulator
(:func:`fsmcheck.analyses.simulate.reactions`), enumerating every input symbol; the engine,
the flattened machine and its ``.fsm`` text must agree with it: reachable state counts,
``never`` verdicts and shortest counterexample lengths, and behaviors.
"""

from __future__ import annotations

import itertools
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass

from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.invariants import check_never
from fsmcheck.analyses.simulate import behaviors, is_trace, reactions
from fsmcheck.analyses.system_replay import is_system_trace
from fsmcheck.compose.as_text import system_fsm_text
from fsmcheck.compose.build import make_system
from fsmcheck.compose.flatten import flatten
from fsmcheck.engine.model import StateSpace
from fsmcheck.engine.search import explore
from fsmcheck.lang.loader import load_text
from fsmcheck.model import expr as E
from fsmcheck.model.machine import Assignment, Machine, Symbol, Transition, Variable
from fsmcheck.model.system import Member, System

EXTERNAL = ("a", "b")


def guard_over(signals: list[str], var: bool) -> st.SearchStrategy[E.Expr]:
    atoms: list[E.Expr] = [E.Signal(s) for s in signals] + [E.TRUE]
    if var:
        atoms += [E.Compare("<", E.Var("n"), E.IntLit(2)), E.Compare("==", E.Var("n"),
                                                                     E.IntLit(0))]
    leaf = st.sampled_from(atoms)
    return st.recursive(leaf, lambda sub: st.one_of(
        sub.map(E.Not), st.lists(sub, min_size=2, max_size=2).map(lambda x: E.And(tuple(x))),
        st.lists(sub, min_size=2, max_size=2).map(lambda x: E.Or(tuple(x)))), max_leaves=3)


@st.composite
def member_machine(draw: st.DrawFn, index: int, readable: list[str]) -> Machine:
    inputs = draw(st.lists(st.sampled_from(readable), unique=True, max_size=3)) \
        if readable else []
    outputs = [f"o{index}{k}" for k in range(draw(st.integers(1, 2)))]
    states = [f"s{index}{k}" for k in range(draw(st.integers(1, 3)))]
    has_var = draw(st.booleans())
    transitions = []
    for s in states:
        for _ in range(draw(st.integers(0 if len(states) > 1 else 1, 3))):
            assigns: tuple[Assignment, ...] = ()
            if has_var and draw(st.booleans()):
                rhs = draw(st.sampled_from([E.IntLit(0), E.Arith("+", E.Var("n"),
                                                                 E.IntLit(1))]))
                assigns = (Assignment("n", rhs),)
            transitions.append(Transition(
                s, draw(st.sampled_from(states)), draw(guard_over(inputs, has_var)),
                frozenset(draw(st.lists(st.sampled_from(outputs), unique=True))), False,
                assigns, 10 + len(transitions)))
    variables = (Variable("n", 0, 2, 0),) if has_var else ()
    stutter = draw(st.booleans()) and draw(st.booleans())
    initial = draw(st.lists(st.sampled_from(states), min_size=1, max_size=2, unique=True))
    return Machine(f"M{index}", tuple(inputs), tuple(outputs), tuple(states), tuple(initial),
                   tuple(transitions), stutter, variables)


@st.composite
def systems(draw: st.DrawFn) -> System:
    asynchronous = draw(st.booleans()) and draw(st.booleans())
    n = draw(st.integers(1, 3))
    machines: list[Machine] = []
    for i in range(n):
        readable = list(EXTERNAL)
        if not asynchronous:  # a cascade: read outputs of the members built before
            readable += [o for m in machines for o in m.outputs]
        machines.append(draw(member_machine(i, readable)))
    order = draw(st.permutations(range(n)))  # declaration order need not be causal
    members = tuple(Member(machines[i].name, machines[i]) for i in order)
    outputs = [o for m in machines for o in m.outputs]
    hidden = frozenset(draw(st.lists(st.sampled_from(outputs), unique=True, max_size=1)))
    return make_system("S", members, hidden, asynchronous)


Local = tuple[str, tuple[tuple[str, int | bool], ...]]


@dataclass
class Reference:
    dist: dict[tuple[Local, ...], int]
    edges: list[tuple[tuple[Local, ...], Symbol, Symbol, tuple[Local, ...] | None]]


def _symbols(inputs: tuple[str, ...]) -> list[Symbol]:
    return [frozenset(c) for k in range(len(inputs) + 1)
            for c in itertools.combinations(inputs, k)]


def _react(system: System, here: tuple[Local, ...], x: Symbol
           ) -> Iterator[tuple[Symbol, tuple[Local, ...] | None]]:
    members = system.members
    if system.asynchronous:
        for i, m in enumerate(members):
            mode, vals = here[i]
            for r in reactions(m.machine, mode, x & frozenset(m.machine.inputs), vals):
                nxt = None if r.violation else tuple(
                    (r.target, r.valuation) if j == i else here[j] for j in range(len(here)))
                yield r.output - system.hidden, nxt
        return

    def go(k: int, emitted: frozenset[str], after: dict[int, Local], bad: bool
           ) -> Iterator[tuple[Symbol, tuple[Local, ...] | None]]:
        if k == len(members):
            nxt = None if bad else tuple(after[i] for i in range(len(members)))
            yield emitted - system.hidden, nxt
            return
        i = system.order[k]
        m = members[i].machine
        mode, vals = here[i]
        for r in reactions(m, mode, (x | emitted) & frozenset(m.inputs), vals):
            yield from go(k + 1, emitted | r.output, {**after, i: (r.target, r.valuation)},
                          bad or r.violation is not None)

    yield from go(0, frozenset(), {}, False)


def reference(system: System) -> Reference:
    starts = itertools.product(*(
        [(s, tuple((v.name, v.initial) for v in m.machine.variables))
         for s in m.machine.initial] for m in system.members))
    dist: dict[tuple[Local, ...], int] = {}
    queue: deque[tuple[Local, ...]] = deque()
    for s in starts:
        if s not in dist:
            dist[s] = 0
            queue.append(s)
    edges = []
    while queue:
        here = queue.popleft()
        for x in _symbols(system.inputs):
            for out, nxt in _react(system, here, x):
                edges.append((here, x, out, nxt))
                if nxt is not None and nxt not in dist:
                    dist[nxt] = dist[here] + 1
                    queue.append(nxt)
    return Reference(dist, edges)


@st.composite
def properties(draw: st.DrawFn, system: System) -> E.Expr:
    atoms: list[E.Expr] = [E.Signal(s) for s in (*system.inputs, *system.outputs)]
    atoms += [E.InState(s, m.name) for m in system.members for s in m.machine.states]
    leaf = st.sampled_from(atoms)
    return draw(st.recursive(leaf, lambda sub: st.one_of(
        sub.map(E.Not), st.lists(sub, min_size=2, max_size=2).map(lambda x: E.And(tuple(x))),
        st.lists(sub, min_size=2, max_size=2).map(lambda x: E.Or(tuple(x)))), max_leaves=3))


def _holds_on_state(g: E.Expr, state: tuple[Local, ...], system: System,
                    present: frozenset[str] = frozenset()) -> bool:
    modes: dict[str | None, str] = {m.name: s[0] for m, s in
                                    zip(system.members, state, strict=True)}
    return E.holds(g, present, {}, modes)


@settings(max_examples=60)
@given(systems())
def test_reachable_counts_agree_with_brute_force(system: System) -> None:
    ref = reference(system)
    space = StateSpace(system)
    search = explore(space, stop_on_violation=False)
    assert search.complete
    assert search.count == len(ref.dist)
    assert search.depth == max(ref.dist.values())
    for code in search.states:  # the search's fast path agrees with the edges
        assert space.successors(code) == [e.target for e in space.edges(code)]


@settings(max_examples=80)
@given(st.data())
def test_never_verdicts_and_shortest_counterexamples_agree(data: st.DataObject) -> None:
    system = data.draw(systems())
    g = data.draw(properties(system))
    ref = reference(system)
    candidates = []
    for here, x, out, nxt in ref.edges:
        if nxt is None:
            candidates.append(ref.dist[here] + 1)  # a range violation
        elif E.signals_of(g) and _holds_on_state(g, here, system, x | out):
            candidates.append(ref.dist[here] + 1)
    if not E.signals_of(g):
        candidates += [d for s, d in ref.dist.items() if _holds_on_state(g, s, system)]
    r = check_never(system, g)
    assert r.status == ("fails" if candidates else "holds")
    if candidates:
        trace = r.counterexample
        assert trace is not None
        n = len(trace.steps) + (1 if trace.blocked is not None else 0)
        assert n == min(candidates)
        assert is_system_trace(system, trace) is None
        if trace.blocked is None:
            assert is_trace(flatten(system), trace) is None


@settings(max_examples=40)
@given(st.data())
def test_compose_text_parses_back_with_the_same_behaviors(data: st.DataObject) -> None:
    system = data.draw(systems())
    flat = flatten(system)
    every = load_text(system_fsm_text(system, all_states=True)).machine("S")
    reachable = load_text(system_fsm_text(system)).machine("S")
    assert len(every.states) == len(flat.states)
    assert len(reachable.states) <= len(flat.states)
    for _ in range(3):
        xs = data.draw(st.lists(st.sampled_from(_symbols(system.inputs)), max_size=4))
        expected = _reference_behaviors(system, xs)
        assert behaviors(flat, xs) == expected
        assert behaviors(every, xs) == expected
        assert behaviors(reachable, xs) == expected


def _reference_behaviors(system: System, xs: list[Symbol]) -> frozenset[tuple[Symbol, ...]]:
    starts = list(itertools.product(*(
        [(s, tuple((v.name, v.initial) for v in m.machine.variables))
         for s in m.machine.initial] for m in system.members)))
    runs: set[tuple[tuple[Local, ...], tuple[Symbol, ...]]] = {(s, ()) for s in starts}
    for x in xs:
        runs = {(nxt, (*outs, out)) for here, outs in runs
                for out, nxt in _react(system, here, x) if nxt is not None}
    return frozenset(outs for _s, outs in runs)


@st.composite
def feedback_systems(draw: st.DrawFn) -> System:
    """Synchronous systems whose members may read each other's outputs (loops)."""
    n = draw(st.integers(2, 3))
    counts = [draw(st.integers(1, 2)) for _ in range(n)]
    every_output = [f"o{i}{k}" for i in range(n) for k in range(counts[i])]
    machines = []
    for i in range(n):
        own = {f"o{i}{k}" for k in range(counts[i])}
        readable = [*EXTERNAL, *(o for o in every_output if o not in own)]
        m = draw(member_machine(i, readable))
        machines.append(Machine(m.name, m.inputs, tuple(sorted(own)), m.states, m.initial,
                                tuple(Transition(t.source, t.target, t.guard,
                                                 frozenset(o for o in t.outputs if o in own),
                                                 False, t.assignments, t.line)
                                      for t in m.transitions), m.stutter, m.variables))
    return make_system("S", tuple(Member(m.name, m) for m in machines))


def _consistent_reachable(system: System) -> set[tuple[Local, ...]]:
    """Reachable states when loop signals may take any value the members confirm (every
    constructive answer is among these)."""
    starts = set(itertools.product(*(
        [(s, tuple((v.name, v.initial) for v in m.machine.variables))
         for s in m.machine.initial] for m in system.members)))
    seen, todo = set(starts), list(starts)
    internal = sorted(system.internal)
    while todo:
        here = todo.pop()
        for x in _symbols(system.inputs):
            for k in range(len(internal) + 1):
                for guess in itertools.combinations(internal, k):
                    g = frozenset(guess)
                    per = [reactions(m.machine, mode, (x | g) & frozenset(m.machine.inputs),
                                     vals) for m, (mode, vals) in zip(system.members, here,
                                                                      strict=True)]
                    for combo in itertools.product(*per):
                        if frozenset().union(*(r.output for r in combo)) & system.internal \
                                != g or any(r.violation for r in combo):
                            continue
                        nxt = tuple((r.target, r.valuation) for r in combo)
                        if nxt not in seen:
                            seen.add(nxt)
                            todo.append(nxt)
    return seen


@settings(max_examples=60)
@given(feedback_systems())
def test_constructive_feedback_reactions_replay_and_are_consistent(system: System) -> None:
    from fsmcheck.analyses.statespace import replayed, trace_to
    from fsmcheck.lang.lower_system import _not_constructive

    if _not_constructive(system) is not None:
        return  # rejected when loaded; the unit tests cover that message
    space = StateSpace(system)
    search = explore(space, stop_on_violation=False)
    assert search.complete
    for i, code in enumerate(search.states):
        for e in space.edges(code):
            replayed(system, trace_to(search, i, e))  # raises if the simulator disagrees
    mine = {tuple(c.decode(x) for c, x in zip(space.components, space.unpack(code),
                                              strict=True))
            for code in search.states}
    assert mine <= _consistent_reachable(system)
