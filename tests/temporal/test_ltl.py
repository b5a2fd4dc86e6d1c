"""LTL: the checker against the reference semantics on lassos, simplification laws, and
counterexamples that replay and close."""

from __future__ import annotations

import doctest
import importlib

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.lang import formula as T
from fsmcheck.lang.loader import load_file
from fsmcheck.model import expr as E
from fsmcheck.model.machine import Machine, Transition
from fsmcheck.model.trace import Trace
from fsmcheck.temporal.fairness import Fairness
from fsmcheck.temporal.ltl import check_ltl, holds_on_lasso, is_cosafe, simplify, to_buchi

from .formulas import atoms, ltl_formulas

Letter = tuple[frozenset[str], dict[str, int | bool], dict[str | None, str]]

LIGHT = load_file("specs/traffic_light.fsm").machine("TrafficLight")


def assert_closes(trace: Trace) -> None:
    """A lasso's loop closes: the state after the last step is the state at loop_start."""
    assert trace.loop_start is not None
    start = trace.steps[trace.loop_start]
    assert (start.state, dict(start.vars)) == (trace.final, dict(trace.final_vars))


@st.composite
def lassos(draw: st.DrawFn) -> tuple[Machine, list[Letter], int]:
    """A machine with exactly one run: states s0..s(n-1) in a row, then back to s(loop)."""
    n = draw(st.integers(1, 5))
    loop = draw(st.integers(0, n - 1))
    outs = [draw(st.frozensets(st.sampled_from(("x", "y")))) for _ in range(n)]
    states = tuple(f"s{i}" for i in range(n))
    ts = tuple(Transition(states[i], states[i + 1] if i + 1 < n else states[loop], E.TRUE,
                          outs[i], line=10 + i) for i in range(n))
    m = Machine("Word", (), ("x", "y"), states, ("s0",), ts)
    return m, [(outs[i], {}, {None: states[i]}) for i in range(n)], loop


WORD_ATOMS = atoms(signals=("x", "y"), states=("s0", "s1"))


@settings(max_examples=150, deadline=None)
@given(lassos(), ltl_formulas(WORD_ATOMS, max_leaves=6))
def test_the_checker_agrees_with_the_semantics_on_one_run(
        word: tuple[Machine, list[Letter], int], f: T.Formula) -> None:
    m, letters, loop = word
    r = check_ltl(m, f)
    assert r.status == ("holds" if holds_on_lasso(f, letters, loop) else "fails")
    if r.status == "fails":
        assert r.counterexample is not None
        if r.counterexample.loop_start is not None:
            assert_closes(r.counterexample)


@settings(max_examples=150, deadline=None)
@given(lassos(), ltl_formulas(WORD_ATOMS, max_leaves=8))
def test_simplification_keeps_the_meaning(word: tuple[Machine, list[Letter], int],
                                          f: T.Formula) -> None:
    _m, letters, loop = word
    assert holds_on_lasso(simplify(f), letters, loop) == holds_on_lasso(f, letters, loop)


def test_the_traffic_light() -> None:
    assert check_ltl(LIGHT, T.parse("G (sigY -> X (sigY || sigR))")).status == "holds"
    states = T.states_named(LIGHT.states)
    assert check_ltl(LIGHT, T.parse("G (green -> sigG || sigY)", atom=states)).status == "holds"
    r = check_ltl(LIGHT, T.parse("G F sigG"))
    assert r.status == "fails" and r.counterexample is not None
    assert_closes(r.counterexample)
    assert all(s.state == "red" for s in r.counterexample.steps)


def test_a_safety_violation_is_a_shortest_bad_prefix() -> None:
    r = check_ltl(LIGHT, T.parse("G (sigG -> X sigG)"))
    assert r.status == "fails" and r.counterexample is not None
    t = r.counterexample
    assert t.loop_start is None and len(t.steps) == 2
    assert "sigG" in t.steps[0].output and "sigG" not in t.steps[1].output


def test_fairness_rules_out_the_runs_that_never_see_a_car() -> None:
    f = T.parse("G F sigG")
    assert check_ltl(LIGHT, f).status == "fails"
    fair = Fairness((E.And((E.Signal("timeR"), E.Signal("isCar"))), E.Signal("timeG"),
                     E.Signal("timeY")))
    assert check_ltl(LIGHT, f, fair).status == "holds"
    # fair in the car only is not enough: the light may wait for timeG forever
    r = check_ltl(LIGHT, f, Fairness((E.Signal("isCar"),)))
    assert r.status == "fails" and r.counterexample is not None
    t = r.counterexample
    assert_closes(t)
    assert t.loop_start is not None
    assert any("isCar" in s.input for s in t.steps[t.loop_start:])


def test_the_automaton_of_a_safety_formula_has_one_sink() -> None:
    b = to_buchi(T.Not(T.parse("G a")))
    assert b.sets == 1 and len(b.sinks) == 1
    assert is_cosafe(simplify(T.Not(T.parse("G (a -> X b)"))))
    assert not is_cosafe(simplify(T.Not(T.parse("G F a"))))


def test_a_limit_gives_unknown_never_holds() -> None:
    from fsmcheck.engine.search import Limits

    system = load_file("specs/intersection.fsm").systems["Intersection"]
    r = check_ltl(system, T.parse("G (sigG -> !pedG)"), limits=Limits(max_states=20))
    assert r.status == "unknown" and "state limit" in r.message


@pytest.mark.parametrize("name", ["fsmcheck.temporal.ltl_normal", "fsmcheck.temporal.ltl_tableau",
                                  "fsmcheck.temporal.ltl_emptiness"])
def test_the_modules_examples_run(name: str) -> None:
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted > 0
