"""The watch box's parser and evaluator (JavaScript, in the page) against fsmcheck's own
(the lark grammar, the lowering of a check's guard, ``expr.value_of``): on generated
expression text, both accept the same texts with the same trees, and the trees have the
same values on generated valuations."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fsmcheck.errors import FsmError
from fsmcheck.explorer import explorer_html, expr_json
from fsmcheck.lang.loader import load_text
from fsmcheck.model.expr import Expr, value_of

from .browser import Page, new_page

MACHINE = """machine M {
    input a, b
    output c
    var n : 0..3 = 0
    var f : bool = false
    states s0, s1
    initial s0
    s0 -> s1 when a && n < 3 / c do n := n + 1
    s0 -> s0 else do f := !f
    s1 -> s0
    check always @
}
"""

SYSTEM = """machine P {
    input a
    output x
    var k : 0..2 = 0
    initial p, q
    p -> q when a / x
    p -> p else
    q -> p do k := 1
}
machine Q {
    input x
    output y
    var m : 0..1 = 0
    var g : bool = true
    initial u
    u -> w when x / y
    u -> u else
    w -> u
    p -> p
}
system S {
    compose P, Q
    check always @
}
"""

SUBJECTS = {"M": MACHINE, "S": SYSTEM}
NAMES = {
    "M": ["a", "b", "c", "n", "f", "s0", "s1", "M.s0", "M.n", "nope", "P.p"],
    "S": ["a", "x", "y", "k", "m", "g", "P.k", "Q.m", "Q.g", "u", "w", "P.q", "Q.p", "p",
          "Q.w", "S", "P.z", "R.u", "P"],
}


def texts(names: list[str]) -> st.SearchStrategy[str]:
    """Expression text in the guard language, well typed or not, with both spellings of
    the operators and optional parentheses (so precedence is exercised)."""
    atoms = st.sampled_from([*names, "true", "false", "0", "1", "2", "3"])

    def grow(inner: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
        binary = st.tuples(inner, st.sampled_from(
            ["&&", "||", "∧", "∨", "==", "!=", "<", "<=", ">", ">=", "+", "-", "*"]), inner)
        return st.one_of(
            binary.map(lambda t: f"{t[0]} {t[1]} {t[2]}"),
            binary.map(lambda t: f"({t[0]}) {t[1]} ({t[2]})"),
            inner.map(lambda t: f"!{t}"), inner.map(lambda t: f"¬({t})"),
            inner.map(lambda t: f"-{t}"), inner.map(lambda t: f"({t})"))

    return st.recursive(atoms, grow, max_leaves=6)


TYPED = {
    "M": (["a", "b", "c", "f", "s0", "s1", "M.s0", "true", "false"], ["n", "M.n", "0", "2"]),
    "S": (["a", "x", "y", "g", "Q.g", "u", "P.q", "Q.w", "true"], ["k", "m", "P.k", "Q.m", "1"]),
}


def typed(subject: str) -> st.SearchStrategy[str]:
    """Well-typed guards (deeper than :func:`texts` tends to accept)."""
    bools, ints = TYPED[subject]
    numbers = st.recursive(st.sampled_from(ints), lambda i: st.one_of(
        st.tuples(i, st.sampled_from(["+", "-", "*"]), i).map(" ".join),
        i.map(lambda t: f"-{t}"), i.map(lambda t: f"({t})")), max_leaves=4)
    comparison = st.tuples(numbers, st.sampled_from(["==", "!=", "<", "<=", ">", ">="]),
                           numbers).map(" ".join)
    return st.recursive(st.one_of(st.sampled_from(bools), comparison), lambda b: st.one_of(
        st.tuples(b, st.sampled_from(["&&", "||", "∧", "∨"]), b).map(" ".join),
        b.map(lambda t: f"!{t}"), b.map(lambda t: f"¬({t})"), b.map(lambda t: f"({t})"),
        st.tuples(b, st.sampled_from(["==", "!="]), b).map(lambda t: f"({t[0]}) {t[1]} ({t[2]})")),
        max_leaves=8)


def python_tree(subject: str, text: str) -> tuple[list[Any] | None, Expr | None]:
    """The tree fsmcheck makes of ``text`` as a check's guard, or None if it rejects it."""
    try:
        spec = load_text(SUBJECTS[subject].replace("@", text))
    except FsmError:
        return None, None
    arg = spec.checks[-1].arg
    assert arg is not None and not isinstance(arg, str)
    return expr_json(arg), arg


@pytest.fixture(scope="module")
def pages(browser: Any, tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Page]]:
    out = {}
    folder = tmp_path_factory.mktemp("watch")
    with new_page(browser) as m, new_page(browser) as s:
        for name, page in (("M", m), ("S", s)):
            spec = load_text(SUBJECTS[name].replace("check always @", ""))
            subject = spec.systems.get(name) or spec.machine(name)
            f = Path(folder) / f"{name}.html"
            f.write_text(explorer_html(subject), encoding="utf-8")
            page.open(f)
            out[name] = page
        yield out
        assert m.problems() == [] and s.problems() == []


JS_COMPILE = """([text]) => {
  try { return {tree: fsmExplorer.compile(text)}; } catch (e) { return {error: e.message}; }
}"""


@settings(max_examples=150, suppress_health_check=[HealthCheck.function_scoped_fixture],
          deadline=None)
@given(subject=st.sampled_from(["M", "S"]), data=st.data())
def test_the_page_parses_guards_as_fsmcheck_does(pages: dict[str, Page], subject: str,
                                                 data: st.DataObject) -> None:
    text = data.draw(st.one_of(texts(NAMES[subject]), typed(subject)), label="text")
    expected, expr = python_tree(subject, text)
    got = pages[subject].page.evaluate(JS_COMPILE, [text])
    if expected is None:
        assert "error" in got, f"the page accepts {text!r}, fsmcheck does not"
        return
    assert got.get("tree") == expected, (text, got)
    assert expr is not None
    # Same values, on a valuation fsmcheck's evaluator can read.
    if subject == "M":
        env: dict[str, int | bool] = {"n": data.draw(st.integers(0, 3)),
                                      "f": data.draw(st.booleans())}
        state: dict[str | None, str] = {None: data.draw(st.sampled_from(["s0", "s1"]))}
        state["M"] = state[None]
        js_state = {"": state[None], "M": state[None]}
    else:
        env = {"P.k": data.draw(st.integers(0, 2)), "Q.m": data.draw(st.integers(0, 1)),
               "Q.g": data.draw(st.booleans())}
        state = {"P": data.draw(st.sampled_from(["p", "q"])),
                 "Q": data.draw(st.sampled_from(["u", "w", "p"]))}
        js_state = {k: v for k, v in state.items() if k is not None}
    present = frozenset(data.draw(st.sets(st.sampled_from(["a", "b", "c", "x", "y"]))))
    ctx = {"present": dict.fromkeys(present, True), "env": env, "state": js_state}
    want = value_of(expr, present, env, state)
    value = pages[subject].page.evaluate("([t, c]) => fsmExplorer.value(t, c)",
                                         [expected, ctx])
    assert value == want, (text, json.dumps(ctx), value, want)
