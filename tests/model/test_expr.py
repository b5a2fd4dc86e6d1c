"""Guards as trees: evaluation, printing, and the round trip through the parser."""

from __future__ import annotations

from typing import Literal

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.lang.loader import load_text
from fsmcheck.model import expr as E

from ..random_machines import extended_guards, guards

SIGNALS = ("a", "b", "c")
INT_VARS = ("n", "m")
BOOL_VARS = ("f",)


def parse_guard(text: str) -> E.Expr:
    """``text`` as the guard of a transition, through the parser and lowering."""
    spec = load_text(
        "machine R {\n"
        f"    input {', '.join(SIGNALS)}\n"
        "    var n : 0..9 = 0\n"
        "    var m : -5..5 = 0\n"
        "    var f : bool = false\n"
        "    initial s\n"
        f"    s -> s when {text}\n"
        "}\n")
    return spec.machine("R").transitions[0].guard


@settings(max_examples=300)
@given(extended_guards(SIGNALS, INT_VARS, BOOL_VARS), st.sampled_from(["fsm", "seed"]))
def test_to_text_parses_back_to_the_same_guard(g: E.Expr,
                                               style: Literal["fsm", "seed"]) -> None:
    text = E.to_text(g, style=style)
    assert parse_guard(text) == g, text


@settings(max_examples=200)
@given(guards(SIGNALS), st.frozensets(st.sampled_from(SIGNALS)))
def test_printing_keeps_the_meaning(g: E.Expr, x: frozenset[str]) -> None:
    assert E.holds(parse_guard(E.to_text(g, "seed")), x) == E.holds(g, x)


@settings(max_examples=200)
@given(st.lists(guards(SIGNALS, max_leaves=3), max_size=4),
       st.frozensets(st.sampled_from(SIGNALS)))
def test_smart_constructors_keep_the_meaning(gs: list[E.Expr], x: frozenset[str]) -> None:
    assert E.holds(E.conj(*gs), x) == all(E.holds(g, x) for g in gs)
    assert E.holds(E.disj(*gs), x) == any(E.holds(g, x) for g in gs)
    for g in gs:
        assert E.holds(E.negate(g), x) == (not E.holds(g, x))


@pytest.mark.parametrize(("text", "tree"), [
    # ! binds tighter than comparison, comparison than &&, && than ||
    ("a || b && c", E.Or((E.Signal("a"), E.And((E.Signal("b"), E.Signal("c")))))),
    ("!a && b", E.And((E.Not(E.Signal("a")), E.Signal("b")))),
    ("!(a && b)", E.Not(E.And((E.Signal("a"), E.Signal("b"))))),
    ("a ∧ ¬b ∨ c", E.Or((E.And((E.Signal("a"), E.Not(E.Signal("b")))), E.Signal("c")))),
    ("n + 1 * m == 3", E.Compare("==", E.Arith("+", E.Var("n"), E.Arith(
        "*", E.IntLit(1), E.Var("m"))), E.IntLit(3))),
    ("n - m - 1 > 0", E.Compare(">", E.Arith("-", E.Arith("-", E.Var("n"), E.Var("m")),
                                              E.IntLit(1)), E.IntLit(0))),
    ("-n < 2 && f", E.And((E.Compare("<", E.Neg(E.Var("n")), E.IntLit(2)), E.Var("f")))),
    ("true", E.TRUE),
    ("false || a", E.Or((E.FALSE, E.Signal("a")))),
])
def test_precedence(text: str, tree: E.Expr) -> None:
    assert parse_guard(text) == tree


def test_holds_on_input_symbols() -> None:
    g = E.And((E.Signal("timeR"), E.Signal("isCar")))
    assert E.holds(g, frozenset({"timeR", "isCar"}))
    assert E.holds(g, frozenset({"timeR", "isCar", "timeG"}))
    assert not E.holds(g, frozenset({"timeR"}))
    assert not E.holds(g, frozenset())


def test_value_of_with_variables_and_states() -> None:
    e = E.Compare(">=", E.Arith("*", E.Var("n"), E.IntLit(2)), E.IntLit(6))
    assert E.holds(e, frozenset(), {"n": 3})
    assert not E.holds(e, frozenset(), {"n": 2})
    with pytest.raises(KeyError):
        E.value_of(E.Var("n"), frozenset())
    assert E.holds(E.InState("red"), frozenset(), state={None: "red"})
    assert not E.holds(E.InState("red", "TL"), frozenset(), state={"TL": "green"})


def test_to_text_styles() -> None:
    g = E.Or((E.And((E.Signal("a"), E.Not(E.Signal("b")))), E.Signal("c")))
    assert E.to_text(g) == "a && !b || c"
    assert E.to_text(g, style="seed") == "a ∧ ¬b ∨ c"
    assert E.to_text(E.And((E.Or((E.Signal("a"), E.Signal("b"))), E.Signal("c")))) == \
        "(a || b) && c"
    assert E.to_text(E.Arith("-", E.Var("n"), E.Arith("-", E.Var("m"), E.IntLit(1)))) == \
        "n - (m - 1)"


def test_signals_of() -> None:
    g = E.And((E.Signal("a"), E.Not(E.Or((E.Signal("b"), E.Var("n"))))))
    assert E.signals_of(g) == frozenset({"a", "b"})
    assert E.variables_of(g) == frozenset({"n"})
