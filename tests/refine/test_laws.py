"""Laws of refinement, simulation and bisimulation, on hundreds of random machines.

Each law is checked against independent evidence where there is any: the plain
simulator's behaviors (brute-force bounded enumeration over every input sequence), and
automata-lib's DFA containment on the machines encoded as automata (tests/refine/
test_oracle.py).
"""

from __future__ import annotations

import itertools
from dataclasses import replace

from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.bisimulation import check_bisimulation
from fsmcheck.analyses.minimise import minimise
from fsmcheck.analyses.refinement import check_containment
from fsmcheck.analyses.simulate import behaviors, is_trace
from fsmcheck.analyses.simulation import check_simulation
from fsmcheck.model.machine import Machine, Symbol, Transition

from .strategies import INPUTS, deterministic_machines, guards, machines

SYMBOLS: list[Symbol] = [frozenset(c) for n in range(len(INPUTS) + 1)
                         for c in itertools.combinations(INPUTS, n)]
DEPTH = 3


def shortest_escape(impl: Machine, spec: Machine, depth: int = DEPTH) -> int | None:
    """The length of the shortest behavior of ``impl`` that ``spec`` lacks, by trying
    every input sequence up to ``depth`` with the plain simulator; None if none."""
    for n in range(1, depth + 1):
        for seq in itertools.product(SYMBOLS, repeat=n):
            if not behaviors(impl, list(seq)) <= behaviors(spec, list(seq)):
                return n
    return None


def _sub_machine(m: Machine, keep: list[bool]) -> Machine:
    """``m`` with some transitions dropped (guards as resolved): fewer behaviors."""
    kept = tuple(t for t, k in zip(m.transitions, keep, strict=False) if k)
    return replace(m, name="Sub", transitions=kept)


@st.composite
def super_machines(draw: st.DrawFn, m: Machine) -> Machine:
    """``m`` with transitions added: more behaviors."""
    extra = []
    for _ in range(draw(st.integers(0, 3))):
        extra.append(Transition(draw(st.sampled_from(m.states)),
                                draw(st.sampled_from(m.states)), draw(guards(m.inputs)),
                                frozenset(draw(st.lists(st.sampled_from(m.outputs),
                                                        unique=True)))))
    return replace(m, name="Super", transitions=(*m.transitions, *extra))


@settings(max_examples=200)
@given(machines(name="A"), machines(name="B"))
def test_containment_agrees_with_bounded_enumeration(a: Machine, b: Machine) -> None:
    r = check_containment(a, b)
    expected = shortest_escape(a, b)
    if r.holds:
        assert expected is None
    else:
        assert r.counterexample is not None
        n = len(r.counterexample.steps)
        assert expected == (n if n <= DEPTH else None)
        assert is_trace(a, r.counterexample) is None


@settings(max_examples=200)
@given(machines())
def test_refinement_simulation_bisimulation_are_reflexive(m: Machine) -> None:
    assert check_containment(m, m).holds
    assert check_simulation(m, m).holds
    assert check_bisimulation(m, m).holds


@settings(max_examples=200)
@given(st.data())
def test_refinement_is_transitive(data: st.DataObject) -> None:
    b = data.draw(machines(name="B"))
    a = _sub_machine(b, data.draw(st.lists(st.booleans(), min_size=len(b.transitions),
                                           max_size=len(b.transitions))))
    c = data.draw(super_machines(b))
    ab, bc, ac = check_containment(a, b), check_containment(b, c), check_containment(a, c)
    assert ab.holds and bc.holds and ac.holds
    # And on arbitrary triples: whenever both premises hold, so does the conclusion.
    x, y, z = (data.draw(machines(name=n, max_states=3)) for n in "XYZ")
    if check_containment(x, y).holds and check_containment(y, z).holds:
        assert check_containment(x, z).holds


@settings(max_examples=200)
@given(machines(name="A"), machines(name="B"))
def test_bisimilar_implies_simulates_implies_refines(a: Machine, b: Machine) -> None:
    for x, y in ((a, b), (a, minimise(a).machine), (_renamed(a), a)):
        if check_bisimulation(x, y).holds:
            assert check_simulation(x, y).holds and check_simulation(y, x).holds
        if check_simulation(x, y).holds:
            assert check_containment(x, y).holds
        if not check_containment(x, y).holds:
            assert not check_simulation(x, y).holds


def _renamed(m: Machine) -> Machine:
    """``m`` with a duplicated state: every initial state gets a twin (bisimilar)."""
    twin = {s: f"{s}_twin" for s in m.initial}
    extra = tuple(replace(t, source=twin[t.source]) for t in m.transitions
                  if t.source in twin)
    return replace(m, name="Twin", states=(*m.states, *twin.values()),
                   initial=tuple(twin.values()), transitions=(*m.transitions, *extra))


@settings(max_examples=200)
@given(machines(name="Impl"), deterministic_machines(name="Spec"))
def test_for_deterministic_specs_simulation_and_containment_coincide(
        impl: Machine, spec: Machine) -> None:
    assert check_simulation(impl, spec).holds == check_containment(impl, spec).holds


@settings(max_examples=200)
@given(machines())
def test_minimise_is_bisimilar_and_no_larger(m: Machine) -> None:
    q = minimise(m).machine
    assert len(q.states) <= len(m.states)
    assert check_bisimulation(m, q).holds
    assert check_containment(m, q).holds and check_containment(q, m).holds
    # A fixpoint: no two states of the quotient are bisimilar.
    assert len(minimise(q).machine.states) == len(q.states)


@settings(max_examples=200)
@given(deterministic_machines(max_states=5))
def test_minimise_of_a_deterministic_machine_is_minimal(m: Machine) -> None:
    q = minimise(m).machine
    # Minimal: every two states of q are distinguished by some behavior.
    for s, t in itertools.combinations(q.states, 2):
        qs, qt = replace(q, initial=(s,)), replace(q, initial=(t,))
        assert not (check_containment(qs, qt).holds and check_containment(qt, qs).holds)
    assert check_containment(m, q).holds and check_containment(q, m).holds


@settings(max_examples=200)
@given(machines(name="A"), machines(name="B"))
def test_simulation_failure_evidence_replays(a: Machine, b: Machine) -> None:
    r = check_simulation(a, b)
    if not r.holds:
        assert r.counterexample is not None and r.pair is not None
        assert is_trace(a, r.counterexample) is None
        assert r.spec_states[0] in b.initial and r.spec_states[-1] == r.pair[1]
    r2 = check_bisimulation(a, b)
    if not r2.holds and r2.counterexample is not None:
        m = a if r2.trace_of == a.name else b
        assert is_trace(m, r2.counterexample) is None
