"""The formula syntax: round trips, precedence, and errors that point into the formula."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given

from fsmcheck.errors import FsmError, FsmSyntaxError
from fsmcheck.lang import formula as T
from fsmcheck.lang.ast import Node
from fsmcheck.lang.loader import load_file
from fsmcheck.model import expr as E

from ..temporal.formulas import ctl_formulas, ltl_formulas

a, b, c = (T.Atom(E.Signal(n)) for n in "abc")


def resolve(node: Node) -> E.Expr:
    """The random formulas' atoms: ``s0``, ``s1`` are states, other names signals."""
    if node.kind == "name" and node.value in (("s0",), ("s1",)):
        return E.InState(node.value[0])  # type: ignore[index]
    return T.plain_atom(node)


@given(ltl_formulas())
def test_ltl_printing_parses_back(f: T.Formula) -> None:
    assert T.parse(T.to_string(f), atom=resolve) == f


@given(ctl_formulas())
def test_ctl_printing_parses_back(f: T.Formula) -> None:
    assert T.parse(T.to_string(f), "ctl", atom=resolve) == f


@pytest.mark.parametrize(("text", "tree"), [
    ("a U b U c", T.Until(a, T.Until(b, c))),
    ("a -> b -> c", T.Implies(a, T.Implies(b, c))),
    ("a && b U c", T.And(a, T.Until(b, c))),
    ("!a U b", T.Until(T.Not(a), b)),
    ("G a || F b", T.Or(T.Always(a), T.Eventually(b))),
    ("X X a <-> b", T.Iff(T.Next(T.Next(a)), b)),
    ("a ∧ ¬b ∨ c", T.Or(T.And(a, T.Not(b)), c)),
    ("G count + 1 >= 3", T.Always(T.Atom(E.Compare(">=", E.Arith("+", E.Var("count"),
                                                                   E.IntLit(1)),
                                                    E.IntLit(3))))),
    ("F Light.green", T.Eventually(T.Atom(E.InState("green", "Light")))),
])
def test_precedence(text: str, tree: T.Formula) -> None:
    assert T.parse(text) == tree


def test_ctl_operators() -> None:
    assert T.parse("A[a U E[b U c]]", "ctl") == T.Quantified(
        "A", T.Until(a, T.Quantified("E", T.Until(b, c))))
    assert T.parse("AG (a -> AF b)", "ctl") == T.Quantified(
        "A", T.Always(T.Implies(a, T.Quantified("A", T.Eventually(b)))))
    assert T.parse("E[a W A[b W c] || a]", "ctl") == T.Quantified(
        "E", T.WeakUntil(a, T.Or(T.Quantified("A", T.WeakUntil(b, c)), a)))


@pytest.mark.parametrize(("text", "logic", "column", "message"), [
    ("G (a ->", "ltl", 8, "expected a formula, found the end of the formula"),
    ("AG a", "ltl", 1, "'AG' is a CTL operator"),
    ("AG (a U b)", "ctl", 7, "'U' needs a path quantifier in CTL"),
    ("G a", "ctl", 1, "'G' needs a path quantifier in CTL"),
    ("AG (a W b)", "ctl", 7, "'W' needs a path quantifier in CTL"),
    ("a $ b", "ltl", 3, "unexpected character '$'"),
    ("count + 1", "ltl", 1, "expected a condition, found a number"),
    ("A[a b]", "ctl", 5, "expected 'U' or 'W', found 'b'"),
    ("(a || b", "ltl", 8, "expected ')'"),
])
def test_errors_point_at_the_token(text: str, logic: T.Logic, column: int,
                                   message: str) -> None:
    with pytest.raises(FsmSyntaxError) as err:
        T.parse(text, logic)
    d = err.value.diagnostics[0]
    assert d.span is not None and d.span.column == column
    assert message in d.message


def test_errors_in_a_spec_carry_file_line_and_column(tmp_path: Path) -> None:
    spec = tmp_path / "bad.fsm"
    spec.write_text("machine M {\n    input a\n    initial s\n    s -> s\n"
                    "    check ltl G (a -> X (a ||| a))\n    check ctl AG gone\n}\n")
    with pytest.raises(FsmError) as err:
        load_file(str(spec))
    text = err.value.render()
    assert f"{spec}:5:30: error: unexpected character '|'" in text
    assert "                                 ^" in text
    assert f"{spec}:6:18: error: undeclared name 'gone' in M" in text
