"""Hypothesis strategies for hostile and broken input: ``.fsm`` text (generated from the
grammar, and mutated), temporal formulas, traces (JSON), logs (CSV and JSON lines) and
input sequences.

The generators aim at the places where input turns into structure: every token of
``fsmcheck/lang/fsm.lark`` (its literal terminals are read from the grammar, its operator
terminals drawn from their regular expressions), nesting around the limit
(:data:`fsmcheck.errors.MAX_NESTING`), unicode and control characters, huge numbers,
line ends of every kind, imports that leave the tree. Sizes stay small where an answer
costs time exponential in them (formulas that ``check`` translates to automata), and
large where only parsing sees them.
"""

from __future__ import annotations

import json
import string
from functools import cache
from typing import Any

from hypothesis import strategies as st

from fsmcheck.errors import MAX_NESTING
from fsmcheck.lang.parser import _parser
from fsmcheck.model.fsm_text import KEYWORDS

# -- tokens ----------------------------------------------------------------------------------


@cache
def literal_tokens() -> tuple[str, ...]:
    """The grammar's literal terminals: keywords and punctuation (``machine``, ``->``)."""
    return tuple(sorted(str(t.pattern.value) for t in _parser().terminals
                        if t.pattern.type == "str"))


@cache
def operator_tokens() -> st.SearchStrategy[str]:
    """The grammar's operator terminals (``||``, ``∧``, ``<=``, ``-``...), drawn from their
    regular expressions."""
    names = ("_OR", "_AND", "_NOT", "CMP_OP", "ADD_OP")
    return st.one_of(*(st.from_regex(t.pattern.to_regexp(), fullmatch=True)
                       for t in _parser().terminals if t.name in names))


CONTROL = "\x00\x01\x07\x08\x0b\x0c\x1b\x1c\x7f\x85\x9b\u2028\u2029\u202e\u2066"
LINE_ENDS = ("\n", "\r\n", "\r", "\f", "\v", "\x85", "\u2028")
UNICODE = "éüßλΩ中文🙂\u00a0\u200d\ufeff\ufffd"
HUGE = ("99999999999999999999999999", "18446744073709551616", "2147483648", "0" * 40,
        "-9223372036854775809", "1" + "0" * 400)

identifiers = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,6}", fullmatch=True).filter(
    lambda s: s not in KEYWORDS)
# A few names used everywhere, so that generated parts refer to each other.
common_names = st.sampled_from(["a", "b", "c", "go", "x", "y", "s", "t", "u", "M", "N", "n"])
names = st.one_of(common_names, common_names, identifiers,
                  st.just("n" * 300), st.sampled_from(sorted(KEYWORDS)))
numbers = st.one_of(st.integers(0, 20).map(str), st.sampled_from(HUGE))


def _quoted(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


strings = st.one_of(
    st.text(string.ascii_letters + string.digits + " ;#()/,:=", max_size=8),
    st.text(UNICODE + CONTROL + '"\\', max_size=6),
).map(_quoted)
values = st.one_of(names, st.integers(0, 99).map(str), strings)


def junk_tokens() -> st.SearchStrategy[str]:
    """Any token the lexer may meet, good or bad."""
    return st.one_of(
        st.sampled_from(literal_tokens()), operator_tokens(), names, numbers, strings,
        st.sampled_from(list(CONTROL)), st.sampled_from(list(UNICODE)),
        st.sampled_from(LINE_ENDS), st.sampled_from(["#", '"', "\\", "'", "&", "|", "~",
                                                     ";", "=>", "..", "[", "]", "$"]))


# -- guards ------------------------------------------------------------------------------------

def _deep(atom: str) -> st.SearchStrategy[str]:
    """Nesting around the limit: just below, at, just above, far above."""
    depth = st.sampled_from([MAX_NESTING - 2, MAX_NESTING, MAX_NESTING + 1, 3 * MAX_NESTING])
    return st.one_of(
        depth.map(lambda k: "!" * k + atom),
        depth.map(lambda k: "(a && " * k + atom + ")" * k),
        depth.map(lambda k: "c == " + "-" * k + "1"),
        depth.map(lambda k: "c == " + " + ".join(["c"] * k)),
        depth.map(lambda k: "(" * k + atom + ")" * k),
    )


# Guards over what machine_text declares (inputs a, b, go, x : {p, "c d"}; var c), so
# that most specs get past the loader into the analyses.
GOOD_ATOMS = ["a", "b", "go", "true", "false", "c == 1", "c < 3", "c + 1 >= 2", "x == p",
              'x == "c d"', "x != p", "c * 2 == c + c", "-c < 1"]
good_guards: st.SearchStrategy[str] = st.recursive(
    st.sampled_from(GOOD_ATOMS),
    lambda inner: st.one_of(
        inner.map(lambda g: f"!{g}" if g.isidentifier() else f"!({g})"),
        st.tuples(inner, st.sampled_from(["&&", "||", "∧", "∨"]), inner).map(" ".join),
        inner.map(lambda g: f"({g})"),
    ),
    max_leaves=6,
)
# Anything the guard grammar's tokens make, nesting past the limit included.
wild_guards: st.SearchStrategy[str] = st.recursive(
    st.one_of(common_names, st.sampled_from([*GOOD_ATOMS, "M.s", "nope", '"v"', "3"])),
    lambda inner: st.one_of(
        st.tuples(st.sampled_from(["!", "¬", "-"]), inner).map("".join),
        st.tuples(inner, operator_tokens(), inner).map(" ".join),
        inner.map(lambda g: f"({g})"),
    ),
    max_leaves=6,
) | _deep("a")
guards = st.one_of(good_guards, good_guards, good_guards, wild_guards)


# -- formulas ----------------------------------------------------------------------------------

_LTL_UNARY = ["G", "F", "X", "!"]
_LTL_BINARY = ["U", "R", "W", "&&", "||", "->", "<->"]


FORMULA_ATOMS = ["a", "b", "go", "y", "z", "true", "false", "c == 1", "x == p", "o == q",
                 "s", "t", "c + 1 > 2"]


def formulas(logic: str, max_leaves: int = 4, wild: bool = True) -> st.SearchStrategy[str]:
    """Formula text: small trees of the logic's operators (small: ``check`` translates
    LTL to automata, exponentially in the operators) over what machine_text declares;
    ``wild``: now and then other atoms or a stray token."""
    atom: st.SearchStrategy[str] = st.sampled_from(FORMULA_ATOMS)
    if wild:
        atom = st.one_of(atom, common_names, st.sampled_from(["M.s", 'x == "a"', "3"]))
    if logic == "ctl":
        def grow(inner: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
            return st.one_of(
                st.tuples(st.sampled_from(["AG ", "EF ", "AX ", "EX ", "AF ", "EG ", "!"]),
                          inner).map("".join),
                st.tuples(st.sampled_from(["A[", "E["]), inner, st.sampled_from([" U ", " W "]),
                          inner).map(lambda p: f"{p[0]}{p[1]}{p[2]}{p[3]}]"),
                st.tuples(inner, st.sampled_from(["&&", "||", "->"]), inner).map(" ".join),
                inner.map(lambda g: f"({g})"))
    else:
        def grow(inner: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
            return st.one_of(
                st.tuples(st.sampled_from(_LTL_UNARY), inner).map(" ".join),
                st.tuples(inner, st.sampled_from(_LTL_BINARY), inner).map(" ".join),
                inner.map(lambda g: f"({g})"))
    tree = st.recursive(atom, grow, max_leaves=max_leaves)
    if not wild:
        return tree
    stray = st.tuples(tree, junk_tokens(), tree).map(" ".join)
    return st.one_of(tree, tree, tree, stray)


def deep_formulas() -> st.SearchStrategy[tuple[str, str]]:
    """(logic, formula) nested around the limit: for commands that only parse them."""
    depth = st.sampled_from([MAX_NESTING - 1, MAX_NESTING, MAX_NESTING + 1, 2000])
    return st.one_of(
        depth.map(lambda k: ("ltl", "(" * k + "a" + ")" * k)),
        depth.map(lambda k: ("ctl", "AG " * k + "a")),
        depth.map(lambda k: ("ltl", " U ".join(["a"] * k))),
        depth.map(lambda k: ("ltl", " && ".join(["a"] * k))),
        depth.map(lambda k: ("ctl", "E[" * k + "a" + " U b]" * k)),
        depth.map(lambda k: ("ltl", "G c == " + "-" * k + "1")),
    )


# -- specs -------------------------------------------------------------------------------------

@st.composite
def machine_text(draw: st.DrawFn, name: str = "M") -> str:
    """A ``machine`` block from the grammar's declarations: mostly consistent (the names
    used are declared), so that the analyses run, with wild parts now and then."""
    wild = draw(st.integers(0, 5)) == 0
    lines = []
    inputs = draw(st.sampled_from(["a, b, go, x : {p, \"c d\"}", "go, x : {p, \"c d\", 3}, b, a"]))
    if wild:
        inputs += ", x2 : {" + ", ".join(draw(st.lists(values, min_size=1, max_size=3))) + "}"
    lines.append(f"input {inputs}")
    lines.append("output y, z, o : {p, q}")
    low, high, init = draw(st.sampled_from([("0", "3", "0"), ("-2", "2", "1"),
                                            ("0", "1", "0"), ("0", "99999999999", "0")]))
    if wild:
        low, high, init = draw(numbers), draw(numbers), draw(numbers)
    lines.append(f"var c : {low}..{high} = {init}")
    states = draw(st.lists(st.sampled_from(["s", "t", "u"]), min_size=1, max_size=3,
                           unique=True))
    if draw(st.booleans()):
        lines.append("states " + ", ".join(states))
    lines.append("initial " + ", ".join(states[: draw(st.integers(1, len(states)))]))
    if draw(st.integers(0, 4)) == 0:
        lines.append("stutter")
    if draw(st.integers(0, 5)) == 0:
        lines.append(f"fair {draw(good_guards)}")
    with_else: set[str] = set()
    for _ in range(draw(st.integers(0, 5))):
        src, dst = draw(st.sampled_from(states)), draw(st.sampled_from(states))
        t = f"{src} -> {dst}"
        kind = draw(st.integers(0, 3))
        if kind == 1:
            t += f" when {draw(guards if wild else good_guards)}"
        elif kind == 2 and (wild or src not in with_else):
            t += " else"
            with_else.add(src)
        if draw(st.booleans()):
            t += " / " + draw(st.sampled_from(["y", "z", "y, z", "o = p", "o = q, y"]))
        if draw(st.integers(0, 3)) == 0:
            t += " do c := " + draw(st.sampled_from(["c + 1", "0", "c - 1", "c * 2", "-c"]))
        lines.append(t)
    others = ["refines N", "simulates N", "equivalent N"] if name == "N" or wild else []
    for _ in range(draw(st.integers(0, 3))):
        lines.append("check " + draw(st.sampled_from(["", "", "not "])) + draw(st.one_of(
            st.sampled_from(["deterministic", "receptive", f"reachable {states[-1]}",
                             *others]),
            good_guards.map(lambda g: f"never {g}"), good_guards.map(lambda g: f"always {g}"),
            formulas("ltl", wild=wild).map(lambda f: f"ltl {f}"),
            formulas("ctl", wild=wild).map(lambda f: f"ctl {f}"))))
    indent = draw(st.sampled_from(["    ", " ", "\t", ""]))
    return f"machine {name} {{\n" + "".join(indent + ln + "\n" for ln in lines) + "}\n"


@st.composite
def system_text(draw: st.DrawFn) -> str:
    members = draw(st.sampled_from(["M, N", "A = M, B = N", "M (y -> a), N", "async M, N",
                                    "M, M", "Missing"]))
    lines = [f"compose {members}"]
    if draw(st.booleans()):
        lines.append("hide " + draw(st.sampled_from(["y", "a", "nope"])))
    if draw(st.booleans()):
        lines.append("check " + draw(st.sampled_from(["deterministic", "receptive",
                                                      "never M.t", "always true"])))
    return "system S {\n" + "".join(f"  {ln}\n" for ln in lines) + "}\n"


IMPORTS = ["lib.fsm", "missing.fsm", "spec.fsm", "../outside/secret.fsm", "/etc/passwd",
           "sub/../lib.fsm", "lib.kiss2", "lib.dot", "/proc/self/status", "", "sub"]


@st.composite
def spec_text(draw: st.DrawFn) -> str:
    """A whole file: imports, one or two machines, maybe a system."""
    parts = [f'import "{i}"\n' for i in draw(st.lists(st.sampled_from(IMPORTS), max_size=2))
             if draw(st.integers(0, 2)) == 0]
    parts.append(draw(machine_text("M")))
    if draw(st.booleans()):
        parts.append(draw(machine_text("N")))
        if draw(st.integers(0, 2)) == 0:
            parts.append(draw(system_text()))
    return "".join(parts)


@st.composite
def mutated(draw: st.DrawFn, text: str) -> str:
    """``text`` after a few edits: tokens inserted, spans deleted, duplicated or moved,
    line ends changed, the file cut short."""
    for _ in range(draw(st.integers(1, 4))):
        n = len(text)
        i = draw(st.integers(0, n))
        j = draw(st.integers(i, min(n, i + 40)))
        op = draw(st.integers(0, 5))
        if op == 0:
            text = text[:i] + draw(junk_tokens()) + text[i:]
        elif op == 1:
            text = text[:i] + text[j:]
        elif op == 2:
            text = text[:i] + text[i:j] * draw(st.integers(2, 3)) + text[i:]
        elif op == 3:
            text = text.replace("\n", draw(st.sampled_from(LINE_ENDS)))
        elif op == 4:
            text = text[:j]
        else:
            text = text[:i] + draw(junk_tokens()) + text[j:]
    return text


# -- traces, logs, input sequences -------------------------------------------------------------

json_scalars = st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70),
                         st.floats(allow_nan=False), st.text(UNICODE + CONTROL + "ab", max_size=5),
                         st.sampled_from(["red", "green", "timeR", "isCar", "sigG", "s"]))
json_values = st.recursive(json_scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=3), st.dictionaries(st.sampled_from(
        ["steps", "state", "input", "output", "vars", "final", "loop_start", "traces",
         "results", "counterexample", "subject"]), inner, max_size=3)), max_leaves=8)


@st.composite
def step_json(draw: st.DrawFn) -> dict[str, Any]:
    signals = st.sampled_from(["timeR", "isCar", "sigG", "sigR", "sigY", "nope", "x=a"])
    return {"state": draw(st.sampled_from(["red", "green", "yellow", "pending", "blue", 3])),
            "input": draw(st.lists(signals, max_size=2)),
            "output": draw(st.lists(signals, max_size=2)), "vars": {}}


@st.composite
def trace_text(draw: st.DrawFn) -> str:
    """A trace file: a well-shaped trace of the traffic light's alphabet, a broken one,
    any JSON, deep nesting, or text that is not JSON."""
    kind = draw(st.integers(0, 4))
    if kind == 0:
        trace = {"steps": draw(st.lists(step_json(), max_size=4)),
                 "final": draw(st.sampled_from(["red", "green", "nope"])),
                 "loop_start": draw(st.one_of(st.none(), st.integers(-1, 5)))}
        wrapper = draw(st.integers(0, 2))
        value: Any = trace if wrapper == 0 else (
            {"traces": [trace]} if wrapper == 1 else
            {"results": [{"subject": "TrafficLight", "line": 1, "counterexample": trace}]})
        return json.dumps(value)
    if kind == 1:
        return json.dumps(draw(json_values))
    if kind == 2:
        k = draw(st.sampled_from([MAX_NESTING, MAX_NESTING + 1, 5000, 100_000]))
        return draw(st.sampled_from(["[" * k, '{"steps": ' + "[" * k, "[" * k + "]" * k]))
    if kind == 3:
        return draw(mutated(json.dumps({"steps": [draw(step_json())], "final": "red",
                                        "loop_start": None})))
    return draw(st.text(max_size=30))


@st.composite
def log_text(draw: st.DrawFn) -> tuple[str, str]:
    """(suffix, text) of a log for ``conform``: CSV with a header of signal names, or
    JSON lines, good or bad."""
    signals = st.sampled_from(["timeR", "isCar", "sigG", "sigR", "sigY", "nope", "time",
                               "\x1b[31m", "a,b", '"q"'])
    if draw(st.booleans()):
        header = draw(st.lists(signals, min_size=1, max_size=5))
        rows = draw(st.lists(st.lists(st.sampled_from(["0", "1", "", "2", "x", "1.0"]),
                                      min_size=len(header), max_size=len(header)),
                             max_size=4))
        text = ",".join(header) + "\n" + "".join(",".join(r) + "\n" for r in rows)
        return ".csv", draw(st.one_of(st.just(text), mutated(text)))
    lines = [json.dumps({"input": draw(st.lists(signals, max_size=2)),
                         "output": draw(st.lists(signals, max_size=2))})
             for _ in range(draw(st.integers(0, 3)))]
    if draw(st.booleans()):
        lines.append(json.dumps(draw(json_values)))
    text = "\n".join(lines) + "\n"
    return ".jsonl", draw(st.one_of(st.just(text), mutated(text)))


input_sequences = st.one_of(
    st.lists(st.lists(st.sampled_from(["a", "b", "go", "x=a", "x=nope", "nope", "{a, b}",
                                       "absent", "{}"]), max_size=2).map(" ".join),
             max_size=4).map("; ".join),
    st.text(string.printable + CONTROL + UNICODE, max_size=20),
)
