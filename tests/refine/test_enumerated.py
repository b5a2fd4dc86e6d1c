"""Refinement, simulation and bisimulation with enumerated signals.

An enumerated signal ``x : {a, b}`` is a group of valued names ``x=a``, ``x=b`` of which
at most one is present (fsmcheck.model.signals). The machines here are built directly
with such names; every pair differs only on the input symbols that are not symbols
(``{x=a, x=b}``), so an analysis whose cubes are not closed under the groups reports a
bogus counterexample, bogus non-determinism or a bogus class.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import pytest
from hypothesis import given, settings

from fsmcheck.analyses import partition
from fsmcheck.analyses.bisimulation import check_bisimulation
from fsmcheck.analyses.minimise import minimise
from fsmcheck.analyses.refinement import check_containment
from fsmcheck.analyses.simulate import is_trace, reactions
from fsmcheck.analyses.simulation import check_simulation
from fsmcheck.model.expr import Signal, conj, disj, negate
from fsmcheck.model.machine import Machine, Symbol, Transition
from fsmcheck.model.signals import is_valid_symbol, symbols

from .strategies import machines

XA, XB = Signal("x=a"), Signal("x=b")
ENUM_INPUTS = ("x=a", "x=b", "go")
OUTPUTS = ("y", "z")


def _a() -> Machine:
    """Deterministic on the valid symbols: x=a / y, x=b / absent, absent / absent."""
    return Machine.build("A", inputs=["x=a", "x=b"], outputs=["y"], initial=["s"],
                         transitions=[("s", "s", XA, ["y"]), ("s", "s", XB, []),
                                      ("s", "s", negate(disj(XA, XB)), [])])


def _b() -> Machine:
    """The same behaviors, written as x=a / y and else."""
    return Machine.build("B", inputs=["x=a", "x=b"], outputs=["y"], initial=["s"],
                         transitions=[("s", "s", XA, ["y"]), ("s", "s", negate(XA), [])])


def _c() -> Machine:
    """Like A, but x=b outputs y: a real difference, on a valid symbol."""
    return Machine.build("C", inputs=["x=a", "x=b"], outputs=["y"], initial=["s"],
                         transitions=[("s", "s", XA, ["y"]), ("s", "s", XB, ["y"]),
                                      ("s", "s", negate(disj(XA, XB)), [])])


def test_containment_both_ways_on_valid_symbols_only() -> None:
    a, b = _a(), _b()
    for impl, spec in ((a, b), (b, a)):
        r = check_containment(impl, spec)
        assert r.holds, r.message
        assert r.counterexample is None


def test_simulation_both_ways() -> None:
    a, b = _a(), _b()
    assert check_simulation(a, b).holds
    assert check_simulation(b, a).holds


@pytest.mark.parametrize("regions", [partition.MAX_REGIONS, 0])
def test_bisimilar_by_regions_and_by_signatures(regions: int,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    # regions=0: the canonical-signature refinement (the fallback for many regions).
    monkeypatch.setattr(partition, "MAX_REGIONS", regions)
    r = check_bisimulation(_a(), _b())
    assert r.holds, r.message
    assert r.classes == (("A.s", "B.s"),)


def test_a_real_difference_has_a_valid_counterexample() -> None:
    a, c = _a(), _c()
    r = check_containment(a, c)
    assert r.status == "fails"
    assert r.counterexample is not None
    assert r.counterexample.seed_notation() == "({x=b}, s, absent)"
    assert is_trace(a, r.counterexample) is None
    s = check_simulation(c, a)
    assert s.status == "fails" and s.counterexample is not None
    assert s.counterexample.seed_notation() == "({x=b}, s, {y})"
    e = check_bisimulation(a, c)
    assert e.status == "fails" and e.counterexample is not None
    assert all(is_valid_symbol(st.input) for st in e.counterexample.steps)


def _with_dead_transition(m: Machine, source: str, target: str) -> Machine:
    """``m`` plus a transition enabled only on ``{x=a, x=b}``, which is not a symbol."""
    dead = Transition(source, target, conj(XA, XB), frozenset(m.outputs), line=0)
    return replace(m, name=m.name + "Dead", transitions=(*m.transitions, dead))


def test_a_transition_only_on_two_values_is_never_taken() -> None:
    a = _a()
    extra = Machine.build("A", inputs=["x=a", "x=b"], outputs=["y"], initial=["s"],
                          states=["s", "t"],
                          transitions=[("s", "s", XA, ["y"]), ("s", "s", XB, []),
                                       ("s", "s", negate(disj(XA, XB)), []),
                                       ("t", "t", None, [])])
    dead = _with_dead_transition(extra, "s", "t")
    assert check_containment(dead, a).holds
    assert check_bisimulation(dead, a).holds
    assert minimise(dead).machine.states == ("s",)


def test_minimise_merges_states_that_differ_only_on_two_values() -> None:
    # s and t react alike to every valid symbol; t also has x=a && x=b / y -> t.
    m = Machine.build("M", inputs=["x=a", "x=b"], outputs=["y"], initial=["s"],
                      transitions=[("s", "t", XA, ["y"]), ("s", "s", negate(XA), []),
                                   ("t", "s", XA, ["y"]), ("t", "t", negate(XA), []),
                                   ("t", "t", conj(XA, XB), [])])
    r = minimise(m)
    assert r.classes == (("s", "t"),)


# -- random machines over an enumerated signal and a pure one ----------------------------

VALID: list[Symbol] = list(symbols(ENUM_INPUTS))
EVERY: list[Symbol] = [frozenset(c) for n in range(len(ENUM_INPUTS) + 1)
                       for c in itertools.combinations(ENUM_INPUTS, n)]


def _contains_on(impl: Machine, spec: Machine, alphabet: list[Symbol]) -> bool:
    """Containment by an explicit subset construction over the given symbols (the plain
    simulator's reactions, no cubes): an independent oracle."""
    seen = {(p, frozenset(spec.initial)) for p in impl.initial}
    todo = list(seen)
    while todo:
        p, ss = todo.pop()
        for x in alphabet:
            for r in reactions(impl, p, x):
                nxt = frozenset(q.target for s in ss for q in reactions(spec, s, x)
                                if q.output == r.output)
                if not nxt:
                    return False
                if (r.target, nxt) not in seen:
                    seen.add((r.target, nxt))
                    todo.append((r.target, nxt))
    return True


def _enum_machines(name: str) -> object:
    return machines(inputs=ENUM_INPUTS, outputs=OUTPUTS, max_states=3, name=name)


@settings(max_examples=200, deadline=None)
@given(_enum_machines("Impl"), _enum_machines("Spec"))
def test_containment_agrees_with_the_valid_symbol_oracle(impl: Machine, spec: Machine) -> None:
    r = check_containment(impl, spec)
    assert r.holds == _contains_on(impl, spec, VALID)
    if not r.holds:
        assert r.counterexample is not None
        assert all(is_valid_symbol(x) for x, _y in r.behavior)


@settings(max_examples=100, deadline=None)
@given(_enum_machines("M"))
def test_dead_transitions_change_no_verdict(m: Machine) -> None:
    dead = _with_dead_transition(m, m.states[0], m.states[-1])
    assert check_containment(dead, m).holds
    assert check_simulation(dead, m).holds
    assert check_bisimulation(dead, m).holds
    assert len(minimise(dead).machine.states) == len(minimise(m).machine.states)
    # The oracle over every subset would see the dead transition (when it changes the
    # behaviors): the analyses must agree with the valid symbols, not with that.
    assert _contains_on(dead, m, VALID)


def test_the_oracle_alphabets_differ() -> None:
    # The dead transitions above are not vacuous: on every subset of the names they are
    # behaviors (y and z together, which A never emits), on the valid symbols they are not.
    a = Machine.build("A", inputs=["x=a", "x=b"], outputs=list(OUTPUTS), initial=["s"],
                      transitions=[("s", "s", XA, ["y"]), ("s", "s", XB, ["z"]),
                                   ("s", "s", negate(disj(XA, XB)), [])])
    dead = _with_dead_transition(a, "s", "s")
    alphabet = [frozenset(c) for n in range(3) for c in itertools.combinations(a.inputs, n)]
    assert not _contains_on(dead, a, alphabet)
    assert _contains_on(dead, a, [x for x in alphabet if is_valid_symbol(x)])
    assert check_containment(dead, a).holds


@pytest.mark.parametrize("regions", [partition.MAX_REGIONS, 0])
def test_a_guard_that_reads_a_mate_for_nothing_is_the_same_guard(
        regions: int, monkeypatch: pytest.MonkeyPatch) -> None:
    # x=b && !x=a is x=b on every valid symbol: the signature diagrams must test x as
    # one many-valued signal, or reading x=a first would make them differ.
    monkeypatch.setattr(partition, "MAX_REGIONS", regions)
    plain = Machine.build("P", inputs=["x=a", "x=b"], outputs=["y"], initial=["s"],
                          transitions=[("s", "s", XB, ["y"]), ("s", "s", negate(XB), [])])
    odd = conj(XB, negate(XA))
    wordy = Machine.build("W", inputs=["x=a", "x=b"], outputs=["y"], initial=["s"],
                          transitions=[("s", "s", odd, ["y"]), ("s", "s", negate(odd), [])])
    r = check_bisimulation(plain, wordy)
    assert r.holds, r.message
