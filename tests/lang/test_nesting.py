"""Deep nesting: a positioned "nested too deeply" error past the limit, never a
RecursionError, and everything downstream works at the limit (issue 14 item 1)."""

from __future__ import annotations

import io
import json
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.simulate import is_trace
from fsmcheck.cli.main import main
from fsmcheck.errors import MAX_NESTING, FsmError, FsmUsageError
from fsmcheck.lang import formula as T
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model import expr as E
from fsmcheck.model.fsm_text import to_fsm_text, without_lines
from fsmcheck.model.machine import Machine, Transition, Variable
from fsmcheck.model.trace import Trace

N = MAX_NESTING
HEAD = "machine M {\n input a, b\n output y\n var c : 0..3 = 0\n initial s\n"
TOO_DEEP = f"nested too deeply (limit {N})"


def cli(*argv: str) -> tuple[int, str, str]:
    """``fsmcheck ARGV`` in this process: exit code, stdout, stderr."""
    out, err = io.TextIOWrapper(io.BytesIO(), encoding="utf-8"), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(list(argv))
    out.seek(0)
    return code, out.buffer.getvalue().decode(), err.getvalue()


def first_error(text: str) -> tuple[int, int, str]:
    with pytest.raises(FsmError) as info:
        load_text(text, "m.fsm")
    d = info.value.diagnostics[0]
    assert d.span is not None
    return d.span.line, d.span.column, d.message


# -- the reproducing inputs of the issue: an error where the limit is crossed ---------------

GUARD_PREFIX = f"{HEAD} s -> s when "  # the guard starts at column 14 of line 6
@pytest.mark.parametrize(("guard", "column"), [
    ("!" * 600 + "a", 14 + N),  # the 101st '!'
    ("(a && " * 500 + "a" + ")" * 500, 14 + 6 * N + 1),  # the 101st '(a && ...' operand
    ("c == " + "-" * 500 + "1", 14 + 5 + N - 1),  # cmp, then the 100th '-'
    ("c == " + " + ".join(["1"] * 3000), 14 + 5 + 2),  # a chain: its first '+'
], ids=["600 not", "500 and", "500 minus", "3000 plus"])
def test_deep_guards_are_positioned_errors(guard: str, column: int) -> None:
    assert first_error(GUARD_PREFIX + guard + "\n}\n") == (6, column, TOO_DEEP)


FORMULA_PREFIX = f"{HEAD} s -> s\n check ltl "  # the formula starts at column 12 of line 7
@pytest.mark.parametrize(("formula", "logic", "column"), [
    ("(" * 101 + "a" + ")" * 101, "ltl", 12 + N),  # the 101st '('
    ("AG " * 2000 + "a", "ctl", 12 + 3 * N),  # the 101st AG
    ("G " * 150 + "a", "ltl", 12 + 2 * N),
    (" && ".join(["a"] * 200), "ltl", 12 + 5 * N + 2),  # the 101st '&&'
    (" U ".join(["a"] * 200), "ltl", 12 + 4 * N + 2),
    ("E[" * 150 + "a" + " U b]" * 150, "ctl", 12 + 2 * N + 1),  # the 101st '['
], ids=["101 parentheses", "2000 AG", "150 G", "200 and", "200 until", "150 EU"])
def test_deep_formulas_are_positioned_errors(formula: str, logic: str, column: int) -> None:
    text = FORMULA_PREFIX.replace("ltl", logic) + formula + "\n}\n"
    assert first_error(text) == (7, column, TOO_DEEP)


@pytest.mark.parametrize("command", [["check"], ["info", "M"], ["render", "M", "-o", "x.dot"]])
def test_every_command_reports_a_deep_formula_with_exit_2(command: list[str],
                                                          tmp_path: Path) -> None:
    spec = tmp_path / "deep.fsm"
    spec.write_text(FORMULA_PREFIX + "(" * 150 + "a" + ")" * 150 + "\n}\n")
    argv = [command[0], str(spec), *command[1:]]
    if command[0] == "render":
        argv[-1] = str(tmp_path / "x.dot")
    code, _, err = cli(*argv)
    assert code == 2
    assert err.startswith(f"{spec}:7:{12 + N}: error: {TOO_DEEP}\n    …")
    assert "^" in err.splitlines()[2] and "internal error" not in err


@pytest.mark.parametrize("command", ["explore", "render", "conform"])
def test_a_deeply_nested_json_input_is_a_positioned_error(command: str,
                                                          tmp_path: Path) -> None:
    spec = tmp_path / "m.fsm"
    spec.write_text(HEAD.replace(" var c : 0..3 = 0\n", "") + " s -> s when a / y\n}\n")
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000)
    log = tmp_path / "log.jsonl"  # a good reaction, then the nesting on line 2
    log.write_text('{"input": ["a"], "output": ["y"]}\n' + "[" * 100_000 + "\n")
    argv = {"explore": ["explore", str(spec), "M", "--trace", str(deep), "-o",
                        str(tmp_path / "x.html")],
            "render": ["render", str(spec), "M", "--highlight-trace", str(deep), "-o",
                       str(tmp_path / "x.svg")],
            "conform": ["conform", str(spec), "M", str(log)]}[command]
    code, _, err = cli(*argv)
    where = f"{log}:2" if command == "conform" else f"{deep}:1"
    assert code == 2
    assert err.startswith(f"{where}:{N + 1}: error: JSON nested too deeply (limit {N})\n")


# -- at the limit everything works ---------------------------------------------------------

def test_guards_at_the_limit_mean_what_they_say() -> None:
    spec = load_text(HEAD + f" s -> s when {'!' * N}a / y\n"
                     f" s -> s when {'(b && ' * (N - 1)}b{')' * (N - 1)} && !a\n"
                     f" s -> s when c == {'-' * (N - 2)}0 && !a && !b\n"
                     " check deterministic\n check receptive\n}\n")
    m = spec.machine("M")
    guards = [t.guard for t in m.transitions]
    # 100 negations are none; the nested conjunction is b; -(-(...0)) is 0 == c
    valuations = [({"a"}, {"c": 0}), ({"b"}, {"c": 0}), (set(), {"c": 0}), (set(), {"c": 1})]
    expected = [[True, False, False], [False, True, False], [False, False, True],
                [False, False, False]]
    for (present, vars_), want in zip(valuations, expected, strict=True):
        assert [E.holds(g, frozenset(present), vars_) for g in guards] == want


def test_formulas_at_the_limit_print_and_parse_back() -> None:
    for text, logic in [("(" * N + "a" + ")" * N, "ltl"), ("G " * N + "a", "ltl"),
                        (" U ".join(["a"] * (N + 1)), "ltl"), ("AG " * N + "a", "ctl"),
                        ("!" * N + "a", "ctl"), (" && ".join(["a"] * (N + 1)), "ltl"),
                        ("E[" * (N - 1) + "a" + " U b]" * (N - 1), "ctl")]:
        f = T.parse(text, logic)  # type: ignore[arg-type]
        assert T.parse(T.to_string(f), logic) == f  # type: ignore[arg-type]
    assert T.parse("(" * N + "a" + ")" * N) == T.Atom(E.Signal("a"))


# Each check nests exactly N deep (in formulas parentheses count, in guards they do not).
AT_LIMIT = {
    # !^100 a is a; !^98 (c == 1) is c == 1, never true (c stays 0)
    "not": f" s -> s when {'!' * N}a / y\n s -> s when !a\n check deterministic\n"
           f" check never {'!' * (N - 2)}(c == 1)\n check always {'!' * (N - 2)}(c == 0)\n",
    # c stays 0: c + c + ... == c and c - c - ... == c
    "arith": f" s -> s when c == {' + '.join(['c'] * N)} / y\n s -> s else\n"
             f" check always c == {' - '.join(['c'] * N)}\n",
    # y exactly when a; !b U !b U ... U !b is !b now, and b may come first
    "ltl": f" s -> s when a / y\n s -> s when !a\n"
           f" check ltl {'(' * (N - 3)}G (a -> y){')' * (N - 3)}\n"
           f" check ltl {'G ' * (N - 3)}(a || !a)\n check ltl {' U '.join(['!b'] * N)}\n",
    "ctl": f" s -> s when a / y\n s -> s when !a\n check ctl {'AG ' * (N - 2)}(a -> y)\n"
           f" check ctl {'!' * (N - 4)}AG (a -> y)\n"
           f" check ctl {'A[' * (N - 3)}true{' U (a || !a)]' * (N - 3)}\n",
}
EXPECTED = {  # (checks that hold, checks that fail): worked out by hand for this machine
    "not": (3, 0), "arith": (1, 0), "ltl": (2, 1), "ctl": (3, 0)}


@pytest.mark.parametrize("name", sorted(AT_LIMIT))
def test_specs_at_the_limit_go_through_every_command(name: str, tmp_path: Path) -> None:
    spec = tmp_path / f"{name}.fsm"
    spec.write_text(HEAD + AT_LIMIT[name] + "}\n")
    code, out, err = cli("check", "--format", "json", "--timeout", "60", str(spec))
    summary = json.loads(out)["summary"]
    holds, fails = EXPECTED[name]
    assert summary == {"holds": holds, "fails": fails, "unknown": 0}, err
    for r in json.loads(out)["results"]:
        if "counterexample" in r:
            trace = Trace.from_json(r["counterexample"])
            assert is_trace(load_file(spec).machine("M"), trace) is None
    for argv in (["check", "--engine", "bmc", "--timeout", "60"], ["info", "M"],
                 ["render", "M", "-o", str(tmp_path / "x.dot")],
                 ["render", "M", "-o", str(tmp_path / "x.svg")],
                 ["export", "M", "--format", "smv"], ["export", "M", "--format", "promela"],
                 ["export", "M", "--format", "dot"], ["export", "M", "--format", "mermaid"],
                 ["explore", "M", "-o", str(tmp_path / "x.html")],
                 ["run", "M", "--inputs", "a; b; a b"]):
        args = [argv[0], *([str(spec)] if argv[0] != "check" else []), *argv[1:]]
        if argv[0] == "check":
            args.append(str(spec))
        code, out, err = cli(*args)
        assert code in (0, 1, 3), (argv, err)
        assert "internal error" not in err and "Traceback" not in err


# -- written text reads back, or is refused (compose, minimise) --------------------------------

LEAVES = [E.Signal("a"), E.Signal("x=p"), E.Compare("==", E.Var("c"), E.Neg(E.IntLit(1))),
          E.Compare("<", E.Var("c"), E.IntLit(2))]


@st.composite
def deep_guards(draw: st.DrawFn) -> E.Expr:
    """A guard nested around the limit: a chain of wrappers over a leaf, each a negation,
    a conjunction or disjunction with another leaf, or arithmetic inside a comparison."""
    g: E.Expr = draw(st.sampled_from(LEAVES))
    number: E.Expr = E.Var("c")
    for _ in range(draw(st.integers(N - 6, N + 3))):
        kind = draw(st.integers(0, 3))
        if kind == 0:
            g = E.Not(g)
        elif kind == 1:
            g = E.And((g, draw(st.sampled_from(LEAVES))))
        elif kind == 2:
            g = E.Or((draw(st.sampled_from(LEAVES)), g))
        else:
            number = E.Arith(draw(st.sampled_from("+-*")), number, E.IntLit(1))
            g = E.And((g, E.Compare("==", number, E.IntLit(0))))
    return g


@settings(max_examples=60)
@given(deep_guards())
def test_fsm_text_writes_what_reads_back_and_refuses_the_rest(guard: E.Expr) -> None:
    m = Machine("D", ("a", "x=p", "x=q"), (), ("s",), ("s",), (Transition("s", "s", guard),),
                variables=(Variable("c", -2, 2, 0),))
    try:
        text = to_fsm_text(m)
    except FsmUsageError as err:
        assert "nested too deeply" in err.render()
        with pytest.raises(FsmError, match="nested too deeply"):  # the parser agrees
            load_text(f"machine D {{\n input a, x : {{p, q}}\n var c : -2..2 = 0\n"
                      f" initial s\n s -> s when {E.to_text(guard)}\n}}\n")
        return
    again = load_text(text).machine("D")
    assert without_lines(again).transitions == without_lines(m).transitions
