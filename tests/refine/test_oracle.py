"""automata-lib as an independent oracle for containment (a test dependency only).

A machine is encoded as an NFA over letters ``input|output`` (every input symbol with
every output symbol): its states plus a fresh start state, every state accepting, since
the behaviors of a machine are prefix-closed. Containment is then L(impl) ⊆ L(spec),
decided by automata-lib's subset construction and DFA inclusion.
"""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings

from fsmcheck.analyses.refinement import check_containment
from fsmcheck.analyses.simulate import reactions
from fsmcheck.model.machine import Machine, Symbol

from .strategies import INPUTS, OUTPUTS, machines

nfa_mod = pytest.importorskip("automata.fa.nfa")
dfa_mod = pytest.importorskip("automata.fa.dfa")


def _symbols(names: tuple[str, ...]) -> list[Symbol]:
    return [frozenset(c) for n in range(len(names) + 1)
            for c in itertools.combinations(names, n)]


def _letter(x: Symbol, y: Symbol) -> str:
    return ",".join(sorted(x)) + "|" + ",".join(sorted(y))


def to_nfa(m: Machine, inputs: tuple[str, ...], outputs: tuple[str, ...]) -> object:
    letters = {_letter(x, y) for x in _symbols(inputs) for y in _symbols(outputs)}
    start = "__start__"
    trans: dict[str, dict[str, set[str]]] = {s: {} for s in (*m.states, start)}
    for s in m.states:
        for x in _symbols(inputs):
            for r in reactions(m, s, x):
                trans[s].setdefault(_letter(x, r.output), set()).add(r.target)
    for s0 in m.initial:
        for letter, targets in trans[s0].items():
            trans[start].setdefault(letter, set()).update(targets)
    return nfa_mod.NFA(states=set(trans), input_symbols=letters, transitions=trans,
                       initial_state=start, final_states=set(trans))


def oracle_contains(impl: Machine, spec: Machine) -> bool:
    a = dfa_mod.DFA.from_nfa(to_nfa(impl, INPUTS, OUTPUTS), minify=False)
    b = dfa_mod.DFA.from_nfa(to_nfa(spec, INPUTS, OUTPUTS), minify=False)
    return bool(a.issubset(b))


@settings(max_examples=300)
@given(machines(name="Impl"), machines(name="Spec"))
def test_containment_agrees_with_automata_lib(impl: Machine, spec: Machine) -> None:
    assert check_containment(impl, spec).holds == oracle_contains(impl, spec)


def test_oracle_on_the_seed_machines() -> None:
    from fsmcheck.lang.loader import load_file

    from ..conftest import SPECS

    tl = load_file(SPECS / "traffic_light.fsm").machine("TrafficLight")
    lo = load_file(SPECS / "light_order.fsm").machine("LightOrder")

    def contains(a: Machine, b: Machine) -> bool:
        na = dfa_mod.DFA.from_nfa(to_nfa(a, tl.inputs, tl.outputs), minify=False)
        nb = dfa_mod.DFA.from_nfa(to_nfa(b, tl.inputs, tl.outputs), minify=False)
        return bool(na.issubset(nb))

    assert contains(tl, lo) and check_containment(tl, lo).holds
    assert not contains(lo, tl) and not check_containment(lo, tl).holds
